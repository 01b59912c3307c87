#include "devices/imu_filter.h"

#include <cmath>

#include <glm/geometric.hpp>

namespace vergence::devices {
namespace {

// Accelerometer readings this far from 1 g (or near free fall) say little about "up".
constexpr double kMinAccel = 0.5 * 9.80665;

// The shortest rotation taking unit vector a onto unit vector b.
glm::dquat rotation_between(const glm::dvec3& a, const glm::dvec3& b) {
    const double c = glm::dot(a, b);
    if (c < -1 + 1e-12) {  // opposite: half a turn about any axis perpendicular to a
        glm::dvec3 axis = glm::cross(glm::dvec3(1, 0, 0), a);
        if (glm::length(axis) < 1e-6) axis = glm::cross(glm::dvec3(0, 1, 0), a);
        axis = glm::normalize(axis);
        return {0.0, axis.x, axis.y, axis.z};
    }
    const glm::dvec3 x = glm::cross(a, b);
    return glm::normalize(glm::dquat(1 + c, x.x, x.y, x.z));
}

}  // namespace

void MahonyFilter::update(const glm::dvec3& gyro, const glm::dvec3& accel, Duration dt) {
    const double a_len = glm::length(accel);
    const bool usable = a_len > kMinAccel;
    if (!initialized_) {
        if (!usable) return;
        // The rotation that takes "up" in the body frame (the reading) onto tracking up.
        q_ = rotation_between(accel / a_len, up_);
        initialized_ = true;
        return;
    }
    const double dt_s = to_seconds(dt);
    if (!(dt_s > 0)) return;
    glm::dvec3 w = gyro;
    if (usable) {
        // Where the estimate says up is, seen from the body; the error rotates it toward the
        // reading.
        const glm::dvec3 v = glm::conjugate(q_) * up_;
        const glm::dvec3 e = glm::cross(accel / a_len, v);
        if (gains_.ki > 0) integral_ += gains_.ki * e * dt_s;
        w += gains_.kp * e + integral_;
    }
    // q' = q (x) (0, w) / 2, integrated over dt and renormalized.
    const glm::dquat dq = q_ * glm::dquat(0.0, w.x, w.y, w.z);
    q_ = glm::normalize(glm::dquat(q_.w + 0.5 * dt_s * dq.w, q_.x + 0.5 * dt_s * dq.x, q_.y + 0.5 * dt_s * dq.y,
                                   q_.z + 0.5 * dt_s * dq.z));
}

Pose ImuOrientation::update(const glm::dvec3& gyro, const glm::dvec3& accel, Time t) {
    filter_.update(gyro, accel, last_ ? t - *last_ : 0);
    last_ = t;
    Pose p;
    p.angular_velocity = gyro;
    p.validity = kAngularVelocityValid;
    if (filter_.initialized()) {
        p.orientation = filter_.orientation();
        p.validity |= kOrientationValid;
    }
    return p;
}

}  // namespace vergence::devices
