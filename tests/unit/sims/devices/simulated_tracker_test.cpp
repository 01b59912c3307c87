// The simulated tracker's velocities against finite differences of its own pose function
// (an independent derivative), and its motions against their definitions.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include <glm/geometric.hpp>

#include "sims/devices/simulated_tracker.h"

namespace vergence::sims {
namespace {

// Body-frame angular velocity from two orientations h apart: q0^-1 q1 = exp(w h / 2).
glm::dvec3 body_rate(const glm::dquat& q0, const glm::dquat& q1, double h) {
    glm::dquat rel = glm::inverse(q0) * q1;
    if (rel.w < 0) rel = -rel;
    const glm::dvec3 v(rel.x, rel.y, rel.z);
    const double s = glm::length(v);
    if (s < 1e-15) return glm::dvec3(0);
    return v / s * (2 * std::atan2(s, rel.w) / h);
}

void check_velocities(const SimulatedTracker& tr, Time t) {
    const Time h = 1'000'000;  // 1 ms either side
    const auto a = tr.at(t - h).pose, b = tr.at(t + h).pose, p = tr.at(t).pose;
    const glm::dvec3 v = (b.position - a.position) / (2e-3);
    EXPECT_NEAR(glm::length(v - p.linear_velocity), 0.0, 1e-6) << "t " << t;
    const glm::dvec3 w = body_rate(a.orientation, b.orientation, 2e-3);
    EXPECT_NEAR(glm::length(w - p.angular_velocity), 0.0, 1e-6) << "t " << t;
}

TEST(SimulatedTracker, OrbitCirclesTheCentreFacingIt) {
    OrbitMotion m;
    m.centre = {0.1, 0.2, -0.3};
    m.radius_m = 0.5;
    m.period_s = 8;
    const auto tr = SimulatedTracker::orbit(m);
    for (double s : {0.0, 1.0, 2.0, 3.3, 7.9}) {
        const auto p = tr.at(from_seconds(s)).pose;
        const glm::dvec3 r = p.position - m.centre;
        EXPECT_NEAR(glm::length(r), 0.5, 1e-12);
        EXPECT_NEAR(r.y, 0.0, 1e-12);  // a horizontal circle
        // The head's forward (-z) points at the centre, its x axis stays horizontal.
        const glm::dvec3 fwd = p.orientation * glm::dvec3(0, 0, -1);
        EXPECT_NEAR(glm::dot(fwd, -glm::normalize(r)), 1.0, 1e-12);
        EXPECT_NEAR((p.orientation * glm::dvec3(1, 0, 0)).y, 0.0, 1e-12);
        check_velocities(tr, from_seconds(s) + 1);
    }
    // A quarter period later it has gone a quarter turn, anticlockwise from above (+z to +x).
    EXPECT_NEAR(tr.at(from_seconds(2)).pose.position.x, 0.6, 1e-12);
    EXPECT_EQ(tr.at(0).origin, devices::PoseOrigin::exact);
    EXPECT_EQ(tr.at(0).pose.validity, devices::kPoseAllValid);
}

TEST(SimulatedTracker, OrbitParallelToAScreenLooksAtItsCentre) {
    // The demo's motion: 15 cm around (0, 0, 0.65) in the x-y plane, looking at the origin.
    OrbitMotion m;
    m.centre = {0, 0, 0.65};
    m.axis = {0, 0, 1};
    m.radius_m = 0.15;
    m.period_s = 12;
    m.look_at = glm::dvec3(0.0);
    auto tr = SimulatedTracker::orbit(m);
    tr.set_epoch(from_seconds(100));
    // At its epoch the head is at the top of the circle; a quarter turn later on the left.
    EXPECT_NEAR(tr.at(from_seconds(100)).pose.position.y, 0.15, 1e-12);
    EXPECT_NEAR(tr.at(from_seconds(103)).pose.position.x, -0.15, 1e-12);
    for (double s : {100.2, 101.0, 103.0, 107.7}) {
        const auto p = tr.at(from_seconds(s)).pose;
        EXPECT_NEAR(p.position.z, 0.65, 1e-12);
        const glm::dvec3 fwd = p.orientation * glm::dvec3(0, 0, -1);
        EXPECT_NEAR(glm::dot(fwd, glm::normalize(-p.position)), 1.0, 1e-12);
        check_velocities(tr, from_seconds(s));
    }
}

TEST(SimulatedTracker, WobbleVelocitiesMatchItsMotion) {
    WobbleMotion m;
    m.yaw_rad = 0.3;  // large enough that pitch and yaw couple
    m.pitch_rad = 0.4;
    const auto tr = SimulatedTracker::wobble(m);
    for (double s : {0.1, 0.77, 1.5, 2.2, 3.9}) check_velocities(tr, from_seconds(s));
    EXPECT_NEAR(tr.at(0).pose.position.z, 0.65, 1e-15);
}

TEST(SimulatedTracker, StillNeverMoves) {
    const auto tr = SimulatedTracker::still({1, 2, 3});
    EXPECT_EQ(tr.at(0).pose.position, tr.at(from_seconds(100)).pose.position);
    EXPECT_EQ(tr.at(5).pose.linear_velocity, glm::dvec3(0));
}

TEST(SimulatedTracker, KeyframedPath) {
    const glm::dquat turned = glm::angleAxis(std::numbers::pi / 2, glm::dvec3(0, 1, 0));
    auto tr = SimulatedTracker::path({{0, {0, 0, 1}, glm::dquat(1, 0, 0, 0)},
                                      {kNanosPerSecond, {1, 0, 1}, turned},
                                      {3 * kNanosPerSecond, {1, 2, 1}, turned}});
    ASSERT_TRUE(tr);
    EXPECT_NEAR(tr->at(kNanosPerSecond / 2).pose.position.x, 0.5, 1e-12);
    EXPECT_NEAR(tr->at(2 * kNanosPerSecond).pose.position.y, 1.0, 1e-12);
    // Halfway through the turn: 45 degrees about y.
    const glm::dquat half = tr->at(kNanosPerSecond / 2).pose.orientation;
    EXPECT_NEAR(std::abs(glm::dot(half, glm::angleAxis(std::numbers::pi / 4, glm::dvec3(0, 1, 0)))), 1.0, 1e-12);
    check_velocities(*tr, kNanosPerSecond / 3);
    check_velocities(*tr, 2 * kNanosPerSecond);
    // Held before the first and after the last key.
    EXPECT_EQ(tr->at(-5).pose.position, glm::dvec3(0, 0, 1));
    EXPECT_EQ(tr->at(10 * kNanosPerSecond).pose.position, glm::dvec3(1, 2, 1));
    EXPECT_FALSE(SimulatedTracker::path({}));
    const auto bad = SimulatedTracker::path({{5, {}, {}}, {5, {}, {}}});
    ASSERT_FALSE(bad);
    EXPECT_NE(bad.error().message.find("key 1"), std::string::npos);
}

}  // namespace
}  // namespace vergence::sims
