// A sender of ART DTrack2's UDP ASCII output for integration tests, written from the format
// as ART documents it ("DTrack2 User Manual, Technical Appendix" / "DTRACK3 Programmer's Guide",
// whose grammar ART's DTrackSDK parser (DTrackParser.cpp) follows), never from a receiver's
// code. One datagram a frame, lines separated by CR LF:
//   fr <frame counter>
//   ts <seconds since midnight UTC, 6 decimals>
//   6dcal <number of calibrated standard bodies>
//   6d <n> [id qu][sx sy sz eta theta phi][b0 b1 ... b8] ...   (only the tracked bodies)
//   6df2 <defined> <n> [id qu nbt nct][sx sy sz][b0 ... b8][bt ... ct ...]
//   3d <n> [id qu][x y z] ...
//   6dmt 0                                                     (optional: a line to skip)
// Positions in mm (3 decimals), angles in degrees (4 decimals), the rotation matrix column by
// column (6 decimals), qualities 3 decimals, joystick values 2 decimals: the precisions of
// DTrack's own frames. The matrix R turns body coordinates into room coordinates, and the
// angles are those with R = Rx(eta) * Ry(theta) * Rz(phi): checked against three 6d blocks
// quoted in public code that reads DTrack (the example packet of ART's DTrackSDK Python binding,
// an "actual frame sample" comment, a test packet), all three matching it to 1e-6. An untracked flystick keeps its place in 6df2 with quality -1 and zeros (its buttons
// still count); an untracked standard body leaves the 6d line (6dcal still counts it), or, with
// list_lost_bodies, stays in it as [id -1.000] and zeros.
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "base/result.h"

namespace vergence::test {

using DtrackMat3 = std::array<std::array<double, 3>, 3>;  // row-major: m[row][column]

// A rotation of angle_deg about an axis (normalised here), by Rodrigues' formula.
DtrackMat3 dtrack_rotation(std::array<double, 3> axis, double angle_deg);

// DTrack's angles of a rotation matrix, degrees: R = Rx(eta) Ry(theta) Rz(phi).
std::array<double, 3> dtrack_angles(const DtrackMat3& r);

struct DtrackPose {
    std::array<double, 3> pos_m{};  // metres; the sender writes mm
    DtrackMat3 rot{{{1, 0, 0}, {0, 1, 0}, {0, 0, 1}}};
};

// A pose at t_s seconds after the sender started.
using DtrackPoseScript = std::function<DtrackPose(double t_s)>;

// A pose that stays at pos_m and turns about axis from angle0_deg at deg_per_s.
DtrackPoseScript dtrack_spinning(std::array<double, 3> pos_m, std::array<double, 3> axis, double angle0_deg,
                                 double deg_per_s);

struct DtrackInterval {
    double from_s = 0, to_s = 0;  // [from_s, to_s)
    bool holds(double t_s) const { return t_s >= from_s && t_s < to_s; }
};

struct DtrackBodyConfig {
    int id = 0;  // as DTrack writes it: 0 is the first body
    DtrackPoseScript pose;
    std::vector<DtrackInterval> lost;  // not tracked during these
    double quality = 1.0;
};

struct DtrackPress {
    int button = 0;
    DtrackInterval when;
};

struct DtrackFlystickConfig {
    DtrackPoseScript pose;  // ids are 0, 1, ... in config order, as 6df2 requires
    std::vector<DtrackInterval> lost;
    int buttons = 8;  // nbt
    int joysticks = 2;  // nct
    std::vector<DtrackPress> presses;
    // Joystick values in [-1, 1] at t_s; empty: all 0.
    std::function<std::vector<double>(double t_s)> joystick;
};

struct DtrackMarkerConfig {
    int id = 1;
    std::function<std::array<double, 3>(double t_s)> pos_m;
    double quality = 1.0;
};

struct DtrackSenderConfig {
    int port = 5000;  // datagrams go to 127.0.0.1:port
    double rate_hz = 60;
    std::vector<DtrackBodyConfig> bodies;
    std::vector<DtrackFlystickConfig> flysticks;
    std::vector<DtrackMarkerConfig> markers;  // a 3d line only when there are markers or with_3d
    bool with_3d = false;
    bool skip_line = false;  // also a "6dmt 0" line, which a body receiver skips
    bool list_lost_bodies = false;
    std::uint32_t first_frame = 0;
    std::string log_path;  // every datagram sent, as text (see DtrackSender); empty: none
};

// One frame's text, CR LF after every line; ts_s is the ts value (seconds since midnight UTC).
std::string dtrack_frame_text(const DtrackSenderConfig& config, std::uint32_t frame, double t_s, double ts_s);

// Sends frames on its own thread from start() until stop() or destruction. The log holds, per
// frame, a line "frame <fr> <t_s %.17g> <bytes>" and then the datagram's lines as sent (without CR).
class DtrackSender {
public:
    static Result<std::unique_ptr<DtrackSender>> start(DtrackSenderConfig config);
    ~DtrackSender();  // stop()
    DtrackSender(const DtrackSender&) = delete;
    DtrackSender& operator=(const DtrackSender&) = delete;

    void stop();
    std::int64_t frames_sent() const;

    struct Impl;

private:
    explicit DtrackSender(std::unique_ptr<Impl> impl);
    std::unique_ptr<Impl> impl_;
};

}  // namespace vergence::test
