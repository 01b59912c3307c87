// The display file (`--display FILE.json`, issue 18; docs/FORMATS.md "Display files"): the
// room as screens by their corners in tracking space (Kooima's pa, pb, pc), each with its
// output and the MPI rank (node) that drives it, and the room's tracker transform, IPD and
// the viewer's default head. Everything is checked on load; a rig is made from what loaded.
#pragma once

#include <array>
#include <optional>
#include <string>
#include <vector>

#include <glm/vec3.hpp>

#include "application/net_devices.h"
#include "base/result.h"
#include "stereo/output_mode.h"
#include "stereo/rig.h"

namespace vergence::application {

inline constexpr std::size_t kMaxDisplayScreens = 64;
inline constexpr double kDefaultRectangleToleranceM = 1e-3;

struct DisplayScreen {
    std::string name;  // unique; letters, digits, '-' and '_' (a folder name)
    stereo::Screen corners;  // lower_left, lower_right, upper_left: tracking space, metres
    stereo::Extent size;  // the output in pixels (each eye's image, as --size)
    std::optional<std::array<int, 2>> position;  // a window's top-left corner, pixels
    std::optional<int> monitor;  // or the monitor it opens on, by index
    bool fullscreen = false;
    stereo::OutputMode mode = stereo::OutputMode::anaglyph;  // as --stereo, and its default
    int node = 0;  // the MPI rank that drives it
};

struct DisplayFile {
    std::string path;
    std::vector<DisplayScreen> screens;  // 1 to kMaxDisplayScreens
    TrackerTransform tracker_transform;  // tracker space -> tracking space (--tracker-transform)
    double ipd_mm = 63.0;
    std::optional<glm::dvec3> head;  // the viewer's head without a tracker, tracking space
    double rectangle_tolerance_m = kDefaultRectangleToleranceM;
    int nodes = 1;  // ranks 0..nodes-1, each with at least one screen
};

// Reads and checks a display file; an error is one line naming the file and the screen.
Result<DisplayFile> load_display_file(const std::string& path);

// The rig for every screen of the file, in its order (eyes(head, q, i) for screen i), with
// the file's IPD.
stereo::StereoRig display_rig(const DisplayFile& display);

}  // namespace vergence::application
