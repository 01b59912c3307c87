// The multi-screen display path (a CAVE's walls, a powerwall's tiles, a desk of monitors):
// one stereo output per screen, each with its own eye size and output mode, all rendered in
// one OpenGL context from the eyes the rig made for each screen of the one latched head pose
// (ViewRequest::screens). Headless, each screen's frame is composed into its own offscreen
// image; in windows, each screen has a window of its own (its position, monitor, fullscreen),
// sharing the first window's objects: the frame is composed offscreen in the first window's
// context and, once finished, copied into each window's back buffer (both back buffers for
// quad-buffer), where a capture reads it back; present swaps every window, one after another.
#pragma once

#include <array>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "base/result.h"
#include "runtime/display/display.h"
#include "runtime/display/stereo_output.h"

namespace vergence::runtime {

struct ScreenOutputOptions {
    std::string name;  // its image folder's name
    stereo::Extent eye_size{960, 540};
    stereo::OutputMode mode = stereo::OutputMode::anaglyph;
    // A window's place: its top-left corner, or the monitor it opens on, and fullscreen there.
    std::optional<std::array<int, 2>> position;
    std::optional<int> monitor;
    bool fullscreen = false;
};

struct MultiScreenDisplayOptions {
    std::vector<ScreenOutputOptions> screens;  // at least one
    bool windows = false;  // a window per screen; false: headless (EGL)
    bool capture = true;  // windows: read every screen's frame back (frame_image)
    std::string title = "Vergence";  // windows: "<title>: <screen>"
    std::function<void(Key)> on_key;  // windows: keys typed in any of them
    bool single_pass = false;  // each screen's two eyes in one pass where the context can
};

class MultiScreenDisplay final : public Display {
public:
    static Result<std::unique_ptr<MultiScreenDisplay>> create(const MultiScreenDisplayOptions& options);
    ~MultiScreenDisplay() override;

    std::string description() const override;
    bool single_pass() const override;
    void begin_frame(Time) override;
    // Each screen's mode is its own (the display file's); the run's mode does not change it.
    void set_output_mode(stereo::OutputMode) override {}
    // request.screens holds one EyeViews per screen, in the display's order.
    std::span<const View> views(const ViewRequest& request) override;
    void compose() override;
    void finish() override;
    std::size_t screen_count() const override { return screens_.size(); }
    std::string screen_name(std::size_t screen) const override;
    const Image* frame_image(std::size_t screen) override;
    const Image& view_image(std::size_t i) override;
    void present() override;
    stereo::Extent output_extent(std::size_t screen) const override;
    bool has_window() const override { return windows_; }
    MouseState mouse() const override;
    bool close_requested() const override;

private:
    struct Screen;
    explicit MultiScreenDisplay(bool windows, bool capture);

    bool windows_, capture_;
    std::vector<std::unique_ptr<GlContext>> contexts_;  // headless: one; windows: one per screen
    std::vector<std::unique_ptr<Screen>> screens_;  // GL objects of the first context: go first
    std::vector<View> views_;
    std::vector<std::pair<std::size_t, std::size_t>> view_of_;  // views_[i]: (screen, its view)
};

}  // namespace vergence::runtime
