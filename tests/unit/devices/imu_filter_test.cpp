// Mahony's complementary filter against what its equations predict: the first reading sets
// the tilt, the gyroscope integrates exactly, a tilt error decays as exp(-kp t) for small
// angles, and the integral gain cancels a constant gyroscope bias.
#include <gtest/gtest.h>

#include <cmath>

#include <glm/gtc/quaternion.hpp>

#include "devices/imu_filter.h"

namespace vergence::devices {
namespace {

constexpr double kG = 9.80665;
constexpr Duration kMs = kNanosPerMilli;

// The angle between where the estimate puts "up" in the body and where it really is.
double tilt_error_deg(const glm::dquat& estimate, const glm::dquat& truth) {
    const glm::dvec3 up(0, 1, 0);
    const glm::dvec3 a = glm::conjugate(estimate) * up, b = glm::conjugate(truth) * up;
    return glm::degrees(std::acos(std::clamp(glm::dot(a, b), -1.0, 1.0)));
}

glm::dvec3 reading_at_rest(const glm::dquat& truth) { return glm::conjugate(truth) * glm::dvec3(0, kG, 0); }

TEST(MahonyFilter, FirstReadingSetsTheTilt) {
    const glm::dquat truth = glm::angleAxis(glm::radians(30.0), glm::dvec3(1, 0, 0));
    MahonyFilter f;
    EXPECT_FALSE(f.initialized());
    f.update({0, 0, 0}, reading_at_rest(truth), 0);
    ASSERT_TRUE(f.initialized());
    EXPECT_NEAR(tilt_error_deg(f.orientation(), truth), 0.0, 1e-9);
    // Free fall (no usable gravity) does not initialize it.
    MahonyFilter g;
    g.update({0, 0, 0}, {0, 0.1, 0}, 0);
    EXPECT_FALSE(g.initialized());
}

TEST(MahonyFilter, IntegratesTheGyroscope) {
    // Level, turning about the vertical at 0.5 rad/s for 2 s: the yaw is 1 rad; gravity
    // agrees with the estimate all along, so the correction stays zero.
    MahonyFilter f;
    f.update({0, 0, 0}, {0, kG, 0}, 0);
    for (int i = 0; i < 2000; ++i) f.update({0, 0.5, 0}, {0, kG, 0}, kMs);
    const glm::dquat expect = glm::angleAxis(1.0, glm::dvec3(0, 1, 0));
    EXPECT_NEAR(std::abs(glm::dot(f.orientation(), expect)), 1.0, 1e-9);
}

TEST(MahonyFilter, TiltErrorDecaysWithTheProportionalGain) {
    // The device sits still, 5 degrees about x; the estimate starts level (a bad first
    // reading). With a still gyroscope the small-angle error obeys e' = -kp e.
    const double kp = 0.5;
    MahonyFilter f(MahonyGains{kp, 0.0});
    f.update({0, 0, 0}, {0, kG, 0}, 0);  // thinks it is level
    const glm::dquat truth = glm::angleAxis(glm::radians(5.0), glm::dvec3(1, 0, 0));
    for (int i = 0; i < 2000; ++i) f.update({0, 0, 0}, reading_at_rest(truth), kMs);
    // After 2 s: 5 * exp(-1) = 1.84 degrees (the sine in the error makes it a hair more).
    EXPECT_NEAR(tilt_error_deg(f.orientation(), truth), 5.0 * std::exp(-kp * 2.0), 0.02);
    for (int i = 0; i < 18000; ++i) f.update({0, 0, 0}, reading_at_rest(truth), kMs);
    EXPECT_LT(tilt_error_deg(f.orientation(), truth), 5.0 * std::exp(-kp * 20.0) + 1e-3);
}

TEST(MahonyFilter, IntegralGainCancelsAGyroscopeBias) {
    // A gyroscope that reads 0.02 rad/s about x while the device is still. Proportional
    // feedback alone leaves a steady tilt of bias / kp radians; the integral term learns
    // the bias and removes it.
    const glm::dvec3 bias(0.02, 0, 0);
    MahonyFilter p(MahonyGains{0.5, 0.0});
    MahonyFilter pi(MahonyGains{0.5, 0.05});
    for (MahonyFilter* f : {&p, &pi}) {
        f->update({0, 0, 0}, {0, kG, 0}, 0);
        for (int i = 0; i < 120000; ++i) f->update(bias, {0, kG, 0}, kMs);  // 120 s
    }
    const glm::dquat level(1, 0, 0, 0);
    EXPECT_NEAR(tilt_error_deg(p.orientation(), level), glm::degrees(0.02 / 0.5), 0.05);
    EXPECT_LT(tilt_error_deg(pi.orientation(), level), 0.05);
    EXPECT_NEAR(pi.bias_estimate().x, -0.02, 1e-3);
}

}  // namespace
}  // namespace vergence::devices
