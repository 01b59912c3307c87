// Poses as trackers report them, and the interface through which the runtime asks for one
// at a time. A pose is always asked for at a time: `source.at(t)`, never "the latest".
#pragma once

#include <cstdint>
#include <string_view>

#include <glm/gtc/quaternion.hpp>
#include <glm/vec3.hpp>

#include "base/time.h"

namespace vergence::devices {

// Which parts of a pose hold data.
enum PoseValidity : std::uint32_t {
    kPositionValid = 1u << 0,
    kOrientationValid = 1u << 1,
    kLinearVelocityValid = 1u << 2,
    kAngularVelocityValid = 1u << 3,
    kPoseAllValid = 0xFu,
};

// A rigid pose in tracking space (metres, right-handed, y up) with its velocities.
// angular_velocity is in the body frame, rad/s: over a short dt the orientation becomes
// orientation * exp(angular_velocity * dt / 2).
struct Pose {
    glm::dvec3 position{0.0};
    glm::dquat orientation{1.0, 0.0, 0.0, 0.0};  // w, x, y, z
    glm::dvec3 linear_velocity{0.0};  // m/s, tracking space
    glm::dvec3 angular_velocity{0.0};  // rad/s, body frame
    std::uint32_t validity = 0;  // PoseValidity bits
};

// How a pose returned for a requested time was obtained.
enum class PoseOrigin { exact, interpolated, predicted, invalid };
std::string_view pose_origin_name(PoseOrigin o);

struct PoseSample {
    Time time = 0;  // the time the pose is for
    Pose pose;
    PoseOrigin origin = PoseOrigin::invalid;
};

// Anything that can answer "where was (or will be) this tracker at time t".
class PoseSource {
public:
    virtual ~PoseSource() = default;
    virtual PoseSample at(Time t) const = 0;
};

}  // namespace vergence::devices
