// The OpenXR display path (runtime/xr/xr_session.h): the runtime paces the frames (wait_frame
// gives xrWaitFrame's predicted display time on CLOCK_MONOTONIC), the views are the runtime's
// eyes at that time (their poses in LOCAL and their asymmetric fields of view; the stereo
// rig's eyes are not used), each eye renders into its own target at the recommended size, and
// compose writes each into its swapchain image (sRGB-encoded, as the headless frames are);
// present is xrEndFrame with one projection layer, or none when the runtime says not to render.
// The session's end (the runtime's exit, a loss) is close_requested().
#pragma once

#include <memory>
#include <optional>
#include <vector>

#include "base/result.h"
#include "runtime/display/display.h"
#include "runtime/render/compositor.h"
#include "runtime/xr/xr_session.h"

namespace vergence::runtime {

struct XrDisplayOptions {
    std::string application_name = "vergence";
    double near_m = 0.02, far_m = 200.0;  // each eye's clip planes
};

class XrDisplay final : public Display {
public:
    static Result<std::unique_ptr<XrDisplay>> create(const XrDisplayOptions& options);
    ~XrDisplay() override;

    std::string description() const override;
    std::optional<Time> wait_frame() override;
    void begin_frame(Time display_time) override;
    bool should_render() const override { return frame_.should_render && frame_.views_valid; }
    void set_output_mode(stereo::OutputMode) override {}  // a headset shows each eye to its own
    std::span<const View> views(const ViewRequest& request) override;
    void compose() override;
    void finish() override;
    const Image* frame_image(std::size_t) override { return nullptr; }
    const Image& view_image(std::size_t i) override;
    void present() override;
    stereo::Extent output_extent(std::size_t) const override;
    bool close_requested() const override { return session_->over() || error_.has_value(); }

    // Asks the runtime to end the session (the run's end: --frames, Esc, SIGINT).
    void request_exit();
    // The first error the session met (the run then ends), if any.
    const std::optional<Error>& error() const { return error_; }
    const xr::Session& session() const { return *session_; }
    const xr::Frame& frame() const { return frame_; }

private:
    XrDisplay() = default;
    void fail(const Status& s) {
        if (!s && !error_) error_ = s.error();
    }

    std::unique_ptr<GlContext> context_;  // first in, last out: the GL objects below need it
    std::unique_ptr<Compositor> compositor_;
    std::unique_ptr<xr::Session> session_;
    XrDisplayOptions options_;
    std::vector<std::unique_ptr<RenderTarget>> targets_;  // each eye's, linear with depth
    std::unique_ptr<RenderTarget> scratch_;  // view_image's sRGB copy
    std::vector<GLuint> compose_fbos_;  // per view: the acquired swapchain image is attached
    std::vector<View> views_;
    Image view_image_;
    xr::Frame frame_;
    std::optional<Error> error_;
};

}  // namespace vergence::runtime
