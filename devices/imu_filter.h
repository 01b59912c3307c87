// Orientation from an IMU: Mahony's explicit complementary filter (R. Mahony, T. Hamel,
// J.-M. Pflimlin, "Nonlinear Complementary Filters on the Special Orthogonal Group", IEEE
// Trans. Automatic Control 53(5), 2008, the "explicit complementary filter" of section V).
// The gyroscope is integrated; the accelerometer, read as the direction of "up" while the
// device is not accelerating, pulls the estimate's tilt back with a proportional gain kp and
// an integral gain ki that learns the gyroscope's bias. The filter is a complementary
// filter with its crossover at about kp rad/s: below it the accelerometer wins, above it the
// gyroscope. Yaw is not observable without a magnetometer and drifts with the gyroscope.
//
// Defaults: kp = 0.5 rad/s (crossover ~0.08 Hz, so a hand's quick turns come from the
// gyroscope and tilt settles within a few seconds) and ki = 0 (no bias learning), the values
// of the reference implementation that accompanies Madgwick's report on IMU filters.
#pragma once

#include <optional>

#include <glm/gtc/quaternion.hpp>
#include <glm/vec3.hpp>

#include "base/time.h"
#include "devices/pose.h"

namespace vergence::devices {

struct MahonyGains {
    double kp = 0.5;  // rad/s per unit of tilt error
    double ki = 0.0;  // rad/s^2 per unit of tilt error
};

class MahonyFilter {
public:
    explicit MahonyFilter(MahonyGains g = {}, glm::dvec3 up = {0, 1, 0}) : gains_(g), up_(glm::normalize(up)) {}

    // One IMU sample: angular rate in rad/s (body frame), specific force in m/s^2 (body
    // frame; at rest it points up), `dt` since the previous sample. The first sample with a
    // usable accelerometer reading sets the tilt directly (yaw 0).
    void update(const glm::dvec3& gyro_radps, const glm::dvec3& accel_mps2, Duration dt);

    // The device's orientation in tracking space (tracking_from_body); identity until the
    // first update.
    const glm::dquat& orientation() const { return q_; }
    bool initialized() const { return initialized_; }
    const glm::dvec3& bias_estimate() const { return integral_; }  // -(gyro bias) learnt by ki, rad/s

private:
    MahonyGains gains_;
    glm::dvec3 up_;
    glm::dquat q_{1.0, 0.0, 0.0, 0.0};
    glm::dvec3 integral_{0.0};
    bool initialized_ = false;
};

// A 3-DOF tracker from a stream of IMU samples stamped on the timeline: the filter stepped
// by the time between samples, and the pose to put on a pose channel (orientation once the
// filter has its first tilt, and the gyroscope's rate as the body-frame angular velocity).
class ImuOrientation {
public:
    explicit ImuOrientation(MahonyGains g = {}, glm::dvec3 up = {0, 1, 0}) : filter_(g, up) {}
    Pose update(const glm::dvec3& gyro_radps, const glm::dvec3& accel_mps2, Time t);

private:
    MahonyFilter filter_;
    std::optional<Time> last_;
};

}  // namespace vergence::devices
