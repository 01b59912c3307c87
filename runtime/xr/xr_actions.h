// The session's actions (xr_input.h says which): made and attached with the session, synced
// and located each frame. Internal to runtime/xr: it speaks OpenXR's types.
#pragma once

#include <memory>

#include <openxr/openxr.h>

#include "base/result.h"
#include "runtime/xr/xr_input.h"

namespace vergence::runtime::xr {

class Actions {
public:
    // Suggests the bindings and attaches the action set; `base` is the space poses are in.
    static Result<std::unique_ptr<Actions>> create(XrInstance instance, XrSession session, XrSpace base);
    ~Actions();

    // The interaction profile changed (the event): the hands' profiles are asked again.
    void profile_changed() { profiles_stale_ = true; }
    // xrSyncActions (only while focused: otherwise every hand is inactive) and the head and
    // hand poses at `time`.
    Result<InputState> sync(XrTime time, bool focused);
    // A vibration on one hand's haptic output: `duration_ns` long (XR_MIN_HAPTIC_DURATION for
    // the shortest the device can), amplitude 0..1, the runtime's frequency.
    Status pulse(Hand hand, std::int64_t duration_ns, float amplitude);

private:
    Actions() = default;
    struct Handles;
    std::unique_ptr<Handles> h_;
    bool profiles_stale_ = true;
};

}  // namespace vergence::runtime::xr
