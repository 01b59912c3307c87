// The headset's head and the two controllers through OpenXR's input system: one action set
// ("vergence") whose actions (trigger, squeeze, a, b, menu, thumbstick, the grip and aim poses,
// a haptic output) carry the subaction paths /user/hand/left and /user/hand/right, with
// suggested bindings for the five controllers of the OpenXR 1.0 core profiles (khr/simple,
// oculus/touch, valve/index, htc/vive, microsoft/motion); the VIEW space and the two hands'
// pose spaces located in the session's base space at each frame's predicted display time.
#pragma once

#include <array>
#include <cstdint>
#include <string>

#include <glm/gtc/quaternion.hpp>
#include <glm/vec3.hpp>

namespace vergence::runtime::xr {

// A located pose in the session's base space (metres); valid as the runtime's flags say.
struct Located {
    glm::dvec3 position{0.0};
    glm::dquat orientation{1, 0, 0, 0};
    bool position_valid = false, orientation_valid = false;
};

enum class Hand : std::uint8_t { left, right };

// One controller as of the last sync. Booleans from the bound buttons; trigger and squeeze
// 0..1; the thumbstick (or a trackpad) -1..1 with y up, as OpenXR gives it.
struct HandInput {
    bool active = false;  // bound to a controller that is there and the session focused
    std::string profile;  // its interaction profile's path; empty while none is bound
    Located grip, aim;
    float trigger = 0, squeeze = 0, thumb_x = 0, thumb_y = 0;
    bool a = false, b = false, menu = false;
};

struct InputState {
    Located head;  // the VIEW space
    std::array<HandInput, 2> hands;  // left, right
};

// The interaction profiles bindings are suggested for, in the order suggested.
const std::array<const char*, 5>& suggested_profiles();

}  // namespace vergence::runtime::xr
