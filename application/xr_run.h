// A run on a headset (--xr) and the replay of one. The runtime paces the frames; each frame's
// views (their poses and fields of view, as xrLocateViews gave them) are kept in stats.json's
// "xr" object and, when recording, in the session's xr-frames.tsv, so that a replay renders
// the same eyes headless without any runtime. The head, the hands and the controllers are hub
// devices (XrInputs), recorded and replayed like any other.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <glm/vec3.hpp>

#include "application/xr_frames.h"
#include "base/clock.h"
#include "base/result.h"
#include "runtime/xr/xr_input.h"
#include "runtime/xr/xr_session.h"

namespace vergence::sims {
class SimulatedSource;
}  // namespace vergence::sims

namespace vergence::runtime {
class XrDisplay;
}  // namespace vergence::runtime

namespace vergence::application {

// The headset's head, hands and controllers as devices of a simulated source, fed each frame:
//   xr:head         role "head"              the VIEW space's pose
//   xr:right/aim    role "right"             the right controller's aim pose (its ray)
//   xr:right/grip   role "right-grip"        its grip pose
//   xr:right        role "right-controller"  its buttons and thumbstick, as a gamepad
//   xr:left/aim, xr:left/grip, xr:left: "left", "left-grip", "left-controller"
// The run's hand (AppContext::hand) is the right one and its controller the right's buttons
// (run_devices.cpp picks those roles with --xr).
// The controllers are HID gamepads with the simulated gamepad's report descriptor, so that the
// generic HID driver reads them, hid-recorder streams record them and replay gives them back:
// each is one pad: a and b are buttons 1 and 4, menu start (10), squeeze leftshoulder (5: what
// grabs, as a hand grips, in the demo's controls) and the trigger righttrigger (8), each pressed
// past 0.5; the thumbstick (or a trackpad) the X and Y axes, y down as HID has it.
class XrInputs {
public:
    // Adds the devices to `source`.
    explicit XrInputs(sims::SimulatedSource& source);
    // The base space's origin in tracking space (xr_tracking_offset), for the poses published.
    ~XrInputs();
    void set_offset(const glm::dvec3& offset) { offset_ = offset; }
    // The input of one frame, its samples stamped with the frame's display time `t`: they reach
    // the application at the next frame's drain, as they do in a replay of them.
    void publish(const runtime::xr::InputState& input, Time t);

    struct Queues;

private:
    std::shared_ptr<Queues> q_;
    glm::dvec3 offset_{0.0};
};

// What the frame loop's client asks of an XR run each frame: live (the display and the
// inputs) or replayed (the recorded frames, on the replay's clock).
class XrPacer {
public:
    // Live: the display's frames, `inputs` fed with each. `epoch`: the run's start on the
    // timeline; `rest_distance_m`: the screen rig's viewer distance (xr_tracking_offset).
    static Result<std::unique_ptr<XrPacer>> live(runtime::XrDisplay& display, XrInputs& inputs, Time epoch,
                                                 double rest_distance_m);
    // A replay of a session's frames on `clock` (the replay's timeline, whose `epoch` the
    // session's time 0 is).
    static Result<std::unique_ptr<XrPacer>> replay(const std::string& session_dir, Clock& clock, Time epoch,
                                                   double rest_distance_m);
    virtual ~XrPacer() = default;

    // The next frame's display time, nullopt when no more come.
    virtual std::optional<Time> wait_frame() = 0;
    // After the frame's devices are drained: the frame's inputs go out (live).
    virtual void after_drain() {}
    const XrFrameRecord& frame() const { return frame_; }
    // The base space's origin in tracking space (xr_tracking_offset).
    const glm::dvec3& offset() const { return offset_; }
    // Each view's image size.
    int width() const { return width_; }
    int height() const { return height_; }
    // Starts writing the frames into a recording's session folder.
    Status record(const std::string& session_dir);
    // A haptic pulse on a hand (live only).
    virtual void pulse(runtime::xr::Hand, std::int64_t, float) {}
    // stats.json's "xr" object, as JSON text.
    virtual std::string stats_json() const = 0;
    // The end of the run: a live session ends cleanly; its first error, if any.
    virtual Status close() { return {}; }

protected:
    void keep(const XrFrameRecord& f, Time epoch);
    std::string stats_text(const std::string& runtime, const std::string& version,
                           const std::vector<std::string>& states, std::int64_t submitted) const;
    XrFrameRecord frame_;
    glm::dvec3 offset_{0.0};
    int width_ = 0, height_ = 0;
    std::int64_t submitted_ = 0;
    std::vector<XrFrameRecord> frames_;  // for stats.json
    std::optional<XrFramesWriter> writer_;
    Time epoch_ = 0;
};

}  // namespace vergence::application
