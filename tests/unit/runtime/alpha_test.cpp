// Alpha against javax.media.j3d.Alpha's documented behaviour, values worked out by hand.
#include <gtest/gtest.h>

#include <numbers>

#include <glm/gtc/matrix_transform.hpp>

#include "runtime/animation/alpha.h"
#include "runtime/animation/interpolators.h"
#include "runtime/scene/node.h"

namespace vergence::runtime {
namespace {

constexpr Time ms(double v) { return static_cast<Time>(v * 1e6); }

TEST(Alpha, ConstantSpeedRampLoops) {
    const Alpha a(-1, ms(1000));
    EXPECT_DOUBLE_EQ(a.value(0), 0.0);
    EXPECT_DOUBLE_EQ(a.value(ms(250)), 0.25);
    EXPECT_DOUBLE_EQ(a.value(ms(1500)), 0.5);  // second loop
    EXPECT_FALSE(a.finished(ms(1e6)));
}

TEST(Alpha, AcceleratingRamp) {
    // 1 s with 0.25 s ramps: cruise speed v = 1 / (1 - 0.25) = 4/3, acceleration v / 0.25.
    Alpha::Params p;
    p.increasing = ms(1000);
    p.increasing_ramp = ms(250);
    const Alpha a(p);
    EXPECT_NEAR(a.value(ms(125)), 0.5 * (16.0 / 3) * 0.125 * 0.125, 1e-12);  // 1/24
    EXPECT_NEAR(a.value(ms(250)), 1.0 / 6, 1e-12);  // end of ramp
    EXPECT_NEAR(a.value(ms(500)), 0.5, 1e-12);  // v (0.5 - 0.125)
    EXPECT_NEAR(a.value(ms(875)), 1 - 1.0 / 24, 1e-12);
}

TEST(Alpha, RampLongerThanHalfIsClamped) {
    Alpha::Params p;
    p.increasing = ms(1000);
    p.increasing_ramp = ms(900);  // clamped to 500: pure acceleration then deceleration
    const Alpha a(p);
    EXPECT_NEAR(a.value(ms(500)), 0.5, 1e-12);
    EXPECT_NEAR(a.value(ms(250)), 0.5 * 4 * 0.25 * 0.25, 1e-12);  // a = v / r = 2 / 0.5
}

TEST(Alpha, IncreasingAtOneDecreasingAtZero) {
    Alpha::Params p;
    p.mode = Alpha::kIncreasing | Alpha::kDecreasing;
    p.increasing = ms(1000);
    p.at_one = ms(500);
    p.decreasing = ms(1000);
    p.at_zero = ms(500);
    const Alpha a(p);  // period 3 s
    EXPECT_DOUBLE_EQ(a.value(ms(500)), 0.5);
    EXPECT_DOUBLE_EQ(a.value(ms(1200)), 1.0);
    EXPECT_DOUBLE_EQ(a.value(ms(2000)), 0.5);
    EXPECT_DOUBLE_EQ(a.value(ms(2700)), 0.0);
    EXPECT_DOUBLE_EQ(a.value(ms(3250)), 0.25);
}

TEST(Alpha, TriggerPhaseDelayAndLoopCount) {
    Alpha::Params p;
    p.loop_count = 2;
    p.trigger_time = ms(250);
    p.phase_delay = ms(500);
    p.increasing = ms(1000);
    const Alpha a(p);
    EXPECT_DOUBLE_EQ(a.value(ms(700)), 0.0);  // before trigger + delay
    EXPECT_DOUBLE_EQ(a.value(ms(1000)), 0.25);
    EXPECT_DOUBLE_EQ(a.value(ms(2000)), 0.25);  // second loop
    EXPECT_TRUE(a.finished(ms(2750)));
    EXPECT_DOUBLE_EQ(a.value(ms(5000)), 1.0);  // increasing only: ends at one
    p.mode = Alpha::kDecreasing;
    p.decreasing = ms(1000);
    const Alpha d(p);
    EXPECT_DOUBLE_EQ(d.value(ms(100)), 1.0);  // decreasing only starts at one
    EXPECT_DOUBLE_EQ(d.value(ms(1000)), 0.75);
    EXPECT_DOUBLE_EQ(d.value(ms(5000)), 0.0);  // and ends at zero
}

TEST(Alpha, StartTimeShiftsEverything) {
    Alpha::Params p;
    p.start_time = 5 * kNanosPerSecond;
    p.increasing = ms(1000);
    EXPECT_DOUBLE_EQ(Alpha(p).value(5 * kNanosPerSecond + ms(400)), 0.4);
}

TEST(Alpha, RejectsNonsense) {
    Alpha::Params p;
    p.mode = 0;
    EXPECT_THROW(Alpha{p}, std::invalid_argument);
    p = {};
    p.loop_count = 0;
    EXPECT_THROW(Alpha{p}, std::invalid_argument);
    p = {};
    p.increasing = 0;
    EXPECT_THROW(Alpha{p}, std::invalid_argument);
}

TEST(Interpolators, RotationAboutTheAxisFramesY) {
    Transform target;
    RotationInterpolator spin(Alpha(-1, ms(1000)), &target);
    spin.update(ms(250));  // a quarter turn about y: x -> -z
    const glm::dvec4 x = target.matrix() * glm::dvec4(1, 0, 0, 1);
    EXPECT_NEAR(x.x, 0, 1e-12);
    EXPECT_NEAR(x.z, -1, 1e-12);
    // With an axis frame mapping y onto z the same alpha turns x onto y.
    const glm::dmat4 y_to_z = glm::rotate(glm::dmat4(1), std::numbers::pi / 2, glm::dvec3(1, 0, 0));
    RotationInterpolator about_z(Alpha(-1, ms(1000)), &target, 0, 2 * std::numbers::pi, y_to_z);
    about_z.update(ms(250));
    const glm::dvec4 x2 = target.matrix() * glm::dvec4(1, 0, 0, 1);
    EXPECT_NEAR(x2.x, 0, 1e-12);
    EXPECT_NEAR(x2.y, 1, 1e-12);
}

TEST(Interpolators, PositionAndScale) {
    Transform target;
    PositionInterpolator move(Alpha(-1, ms(1000)), &target, 2.0, 4.0);
    move.update(ms(500));
    EXPECT_NEAR(target.matrix()[3].x, 3.0, 1e-12);
    ScaleInterpolator grow(Alpha(-1, ms(1000)), &target, 0.5, 1.5);
    grow.update(ms(750));
    EXPECT_NEAR(target.matrix()[0].x, 1.25, 1e-12);
    EXPECT_NEAR(target.matrix()[1].y, 1.25, 1e-12);
}

}  // namespace
}  // namespace vergence::runtime
