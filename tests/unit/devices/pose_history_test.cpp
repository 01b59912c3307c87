// PoseHistory against an analytic orbit: the head circles at radius r with angular rate w,
// yawing to face the centre.
//  - Interpolation between samples h apart: the chord's midpoint lies r (1 - cos(w h / 2))
//    inside the circle, about r (w h)^2 / 8; the slerp of a constant-rate yaw is exact.
//  - Prediction dt past the last sample with its velocity: |p(t + dt) - p - v dt| =
//    r |(cos(w dt) - 1, sin(w dt) - w dt)|, about r (w dt)^2 / 2 (with a (w dt)^3 / 6 term);
//    q exp(w dt / 2) of a constant yaw rate is exact.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include <glm/geometric.hpp>

#include "devices/pose_history.h"
#include "sims/devices/simulated_tracker.h"

namespace vergence::devices {
namespace {

constexpr double kR = 0.5, kPeriod = 2.0;  // w = pi rad/s
const double kW = 2 * std::numbers::pi / kPeriod;

sims::SimulatedTracker orbit() {
    sims::OrbitMotion m;
    m.radius_m = kR;
    m.period_s = kPeriod;
    return sims::SimulatedTracker::orbit(m);
}

double angle_between(const glm::dquat& a, const glm::dquat& b) {
    return 2 * std::acos(std::min(1.0, std::abs(glm::dot(a, b))));
}

TEST(PoseHistory, ExactAtSamplesInterpolatedBetween) {
    const auto tr = orbit();
    PoseHistory h;
    const Duration step = 10 * kNanosPerMilli;  // 100 Hz
    for (int k = 0; k <= 100; ++k) ASSERT_TRUE(h.add(k * step, tr.at(k * step).pose));
    for (int k = 0; k <= 100; k += 7) {
        const auto s = h.at(k * step);
        EXPECT_EQ(s.origin, PoseOrigin::exact);
        EXPECT_EQ(s.pose.position, tr.at(k * step).pose.position);
    }
    const double h_s = to_seconds(step);
    const double bound = kR * (1 - std::cos(kW * h_s / 2));  // 0.5 (1 - cos(0.0157)) = 6.17e-5 m
    double worst = 0;
    for (int k = 0; k < 100; ++k) {
        const Time t = k * step + step / 2;  // the midpoint: the worst case
        const auto s = h.at(t);
        ASSERT_EQ(s.origin, PoseOrigin::interpolated);
        const auto truth = tr.at(t).pose;
        worst = std::max(worst, glm::length(s.pose.position - truth.position));
        EXPECT_LT(angle_between(s.pose.orientation, truth.orientation), 1e-9);
    }
    EXPECT_NEAR(worst, bound, bound * 1e-3);  // the chord error, no more, no less
}

TEST(PoseHistory, PredictionFollowsVelocityUpToTheHorizon) {
    const auto tr = orbit();
    PoseHistory h(64, 50 * kNanosPerMilli);
    h.add(0, tr.at(0).pose);
    for (double dt_ms : {5.0, 11.1, 25.0, 50.0}) {
        const Time t = static_cast<Time>(dt_ms * 1e6);
        const auto s = h.at(t);
        EXPECT_EQ(s.origin, PoseOrigin::predicted);
        const double a = kW * dt_ms * 1e-3;
        const double bound = kR * std::hypot(std::cos(a) - 1, std::sin(a) - a);  // exact for a circle
        EXPECT_NEAR(glm::length(s.pose.position - tr.at(t).pose.position), bound, 1e-12) << dt_ms;
        EXPECT_LT(angle_between(s.pose.orientation, tr.at(t).pose.orientation), 1e-12) << dt_ms;
    }
    // Beyond the horizon the prediction stops at it.
    EXPECT_EQ(h.at(200 * kNanosPerMilli).pose.position, h.at(50 * kNanosPerMilli).pose.position);
    EXPECT_EQ(h.at(200 * kNanosPerMilli).origin, PoseOrigin::predicted);
}

TEST(PoseHistory, PredictionWithoutVelocityHolds) {
    PoseHistory h;
    Pose p;
    p.position = {1, 2, 3};
    p.linear_velocity = {10, 0, 0};
    p.validity = kPositionValid | kOrientationValid;  // velocity present but not valid
    h.add(0, p);
    EXPECT_EQ(h.at(kNanosPerMilli).pose.position, p.position);
}

TEST(PoseHistory, InvalidOutsideTheWindow) {
    PoseHistory h(8);
    EXPECT_EQ(h.at(0).origin, PoseOrigin::invalid);
    const auto tr = orbit();
    for (int k = 0; k < 20; ++k) h.add(k * kNanosPerMilli, tr.at(k * kNanosPerMilli).pose);
    EXPECT_EQ(h.size(), 8u);
    EXPECT_EQ(h.oldest(), 12 * kNanosPerMilli);  // the oldest twelve were pushed out
    EXPECT_EQ(h.at(11 * kNanosPerMilli).origin, PoseOrigin::invalid);
    EXPECT_EQ(h.at(12 * kNanosPerMilli).origin, PoseOrigin::exact);
    EXPECT_FALSE(h.add(5 * kNanosPerMilli, Pose{}));  // older than the newest: refused
}

TEST(PoseHistory, HoldsASecondAtOneKilohertzByDefault) {
    PoseHistory h;
    for (int k = 0; k < 3000; ++k) h.add(k * kNanosPerMilli, Pose{});
    EXPECT_GE(h.newest() - h.oldest(), kNanosPerSecond);
}

}  // namespace
}  // namespace vergence::devices
