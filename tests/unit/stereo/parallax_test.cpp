// Parallax report and budget against hand-computed numbers (D = 0.65 m, e = 63 mm,
// screen 0.6 m over 960 px; values worked out in the comments).
#include <gtest/gtest.h>

#include "stereo/parallax.h"

namespace vergence::stereo {
namespace {

ParallaxViewing desk() {
    ParallaxViewing v;
    v.eye_separation_m = 0.063;
    v.ipd_m = 0.063;
    v.screen_distance_m = 0.65;
    v.convergence_m = 0.65;
    v.screen_width_m = 0.6;
    v.screen_width_px = 960;
    return v;
}

TEST(Parallax, ValueInAllUnits) {
    // z = 1.3 m (twice the screen distance): P = 63 (1 - 0.65 / 1.3) = 31.5 mm
    // = 31.5 / 600 * 960 = 50.4 px = 5.25 % of the width; 2 atan(31.5 / 1300) = 2.776098 deg.
    const ParallaxValue p = parallax_value(desk(), screen_parallax_m(desk(), 1.3));
    EXPECT_NEAR(p.mm, 31.5, 1e-12);
    EXPECT_NEAR(p.px, 50.4, 1e-9);
    EXPECT_NEAR(p.percent_width, 5.25, 1e-12);
    EXPECT_NEAR(p.degrees, 2.776098397, 1e-8);
    EXPECT_NEAR(screen_parallax_m(desk(), 0.65), 0.0, 1e-15);  // on the screen: none
    EXPECT_LT(screen_parallax_m(desk(), 0.4), 0.0);  // in front: crossed
}

TEST(Parallax, BudgetEdgeForTheCrossedSide) {
    // 1 degree at 0.65 m is 2 * 0.65 * tan(0.5 deg) = 11.3449 mm, reached in front of the
    // screen where 63 (1 - 0.65 / z) = -11.3449: z = 0.550811 m.
    EXPECT_NEAR(crossed_limit_m(desk(), ParallaxBudget{}), 0.011344928, 1e-9);
    EXPECT_TRUE(parallax_report(desk(), 0.549, 1.0, ParallaxBudget{}).crossed_over);
    EXPECT_FALSE(parallax_report(desk(), 0.552, 0.70, ParallaxBudget{}).crossed_over);
}

TEST(Parallax, UncrossedNeverBeyondTheIpd) {
    // A 10 degree uncrossed budget would allow 113.7 mm, but the eyes diverge past the IPD.
    ParallaxBudget wide;
    wide.uncrossed_deg = 10;
    EXPECT_NEAR(uncrossed_limit_m(desk(), wide), 0.063, 1e-15);
    // At infinity parallax tends to the IPD itself: 63 (1 - 0.65 / 1e6) < 63 mm.
    EXPECT_FALSE(parallax_report(desk(), 0.7, 1e6, wide).uncrossed_over);
    ParallaxViewing wider = desk();
    wider.eye_separation_m = 0.07;  // rendered wider than the viewer's eyes
    EXPECT_TRUE(parallax_report(wider, 0.7, 1e3, wide).uncrossed_over);
}

TEST(Parallax, FitEyeSeparation) {
    // Depth 0.5 .. 1.3 m, F = D: P = e k with k_near = 0.65 (1/0.65 - 1/0.5) = -0.3 and
    // k_far = 0.65 (1/0.65 - 1/1.3) = 0.5; the 11.3449 mm limit gives e <= 37.8164 mm from the
    // near side and e <= 22.6899 mm from the far side.
    const double e = fit_eye_separation(desk(), 0.5, 1.3, ParallaxBudget{});
    EXPECT_NEAR(e, 0.022689856, 1e-9);
    ParallaxViewing fitted = desk();
    fitted.eye_separation_m = e;
    EXPECT_FALSE(parallax_report(fitted, 0.5, 1.3, ParallaxBudget{}).over_budget());
    // A scene already inside the budget keeps the full IPD.
    EXPECT_DOUBLE_EQ(fit_eye_separation(desk(), 0.6, 0.7, ParallaxBudget{}), 0.063);
}

}  // namespace
}  // namespace vergence::stereo
