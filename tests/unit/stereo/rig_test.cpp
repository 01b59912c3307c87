// Stereo math against independent values: hand-computed Kooima frusta, the parallel-axis
// asymmetric frustum, three.js StereoCamera's matrices (tests/reference/threejs_stereo.mjs),
// screen parallax through the real matrices, and OpenXR's projection formula.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include <glm/gtc/type_ptr.hpp>

#include "stereo/rig.h"

namespace vergence::stereo {
namespace {

// From tests/reference/threejs_stereo.mjs (three.js 0.160.0, StereoCamera.update):
// W, H, D, ipd, near, far = 0.6, 0.3375, 0.65, 0.063, 0.05, 100; focus 0.65 and 0.5.
constexpr double k_screen_focus_left_projection[16] = {
    2.1666666666666665,   0, 0, 0, 0, 3.8518518518518512, 0, 0, 0.10500000000000000, 0, -1.0010005002501250, -1, 0, 0,
    -0.10005002501250625, 0};
constexpr double k_screen_focus_right_projection[16] = {
    2.1666666666666665,   0, 0, 0, 0, 3.8518518518518512, 0, 0, -0.10500000000000000, 0, -1.0010005002501250, -1, 0, 0,
    -0.10005002501250625, 0};
constexpr double k_screen_focus_left_view[16] = {
    1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0.031500000000000000, 0, -0.65000000000000002, 1};
constexpr double k_screen_focus_right_view[16] = {
    1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, -0.031500000000000000, 0, -0.65000000000000002, 1};
constexpr double k_focus_0_5_left_projection[16] = {
    2.1666666666666665,   0, 0, 0, 0, 3.8518518518518512, 0, 0, 0.13649999999999998, 0, -1.0010005002501250, -1, 0, 0,
    -0.10005002501250625, 0};
constexpr double k_focus_0_5_right_projection[16] = {
    2.1666666666666665,   0, 0, 0, 0, 3.8518518518518512, 0, 0, -0.13649999999999998, 0, -1.0010005002501250, -1, 0, 0,
    -0.10005002501250625, 0};

constexpr double kW = 0.6, kH = 0.3375, kD = 0.65, kIpd = 0.063, kNear = 0.05, kFar = 100;

StereoRig desk_rig() {
    StereoRig rig = StereoRig::for_screen(centred_screen(kW, kH));
    rig.set_ipd(kIpd);
    rig.set_clip(kNear, kFar);
    return rig;
}

void expect_matrix(const glm::dmat4& m, const double (&expected)[16], double tol, const char* what) {
    const double* p = glm::value_ptr(m);
    for (int i = 0; i < 16; ++i) EXPECT_NEAR(p[i], expected[i], tol) << what << " element " << i;
}

const glm::dquat kIdentity(1, 0, 0, 0);

TEST(ScreenRig, CentredHeadGivesTheParallelAxisAsymmetricFrustum) {
    const EyeViews eyes = desk_rig().eyes({0, 0, kD}, kIdentity);
    // Parallel-axis asymmetric frustum (Bourke, "Calculating stereo pairs"): the symmetric
    // frustum of half-height near * tan(fov/2) and the screen's aspect, shifted by
    // -+(ipd/2) near / focus for the left and right eye, focus = the screen distance.
    const double ymax = kNear * (kH / 2) / kD, xmax = ymax * (kW / kH), shift = (kIpd / 2) * kNear / kD;
    EXPECT_NEAR(eyes.left.frustum.left, -xmax + shift, 1e-15);
    EXPECT_NEAR(eyes.left.frustum.right, xmax + shift, 1e-15);
    EXPECT_NEAR(eyes.right.frustum.left, -xmax - shift, 1e-15);
    EXPECT_NEAR(eyes.right.frustum.right, xmax - shift, 1e-15);
    for (const Eye* e : {&eyes.left, &eyes.right}) {
        EXPECT_NEAR(e->frustum.bottom, -ymax, 1e-15);
        EXPECT_NEAR(e->frustum.top, ymax, 1e-15);
        EXPECT_EQ(e->frustum.near, kNear);
        EXPECT_EQ(e->frustum.far, kFar);
    }
    EXPECT_NEAR(eyes.left.position.x, -kIpd / 2, 1e-15);
    EXPECT_NEAR(eyes.right.position.x, kIpd / 2, 1e-15);
}

TEST(ScreenRig, CentredHeadMatchesThreeJsStereoCamera) {
    const EyeViews eyes = desk_rig().eyes({0, 0, kD}, kIdentity);
    expect_matrix(eyes.left.projection, k_screen_focus_left_projection, 1e-12, "left projection");
    expect_matrix(eyes.right.projection, k_screen_focus_right_projection, 1e-12, "right projection");
    expect_matrix(eyes.left.view, k_screen_focus_left_view, 1e-12, "left view");
    expect_matrix(eyes.right.view, k_screen_focus_right_view, 1e-12, "right view");
}

TEST(ScreenRig, ConvergenceMatchesThreeJsFocus) {
    StereoRig rig = desk_rig();
    rig.set_convergence(0.5);
    const EyeViews eyes = rig.eyes({0, 0, kD}, kIdentity);
    expect_matrix(eyes.left.projection, k_focus_0_5_left_projection, 1e-12, "left projection");
    expect_matrix(eyes.right.projection, k_focus_0_5_right_projection, 1e-12, "right projection");
    // The eye separation is kept: the eyes do not move.
    EXPECT_NEAR(eyes.right.position.x - eyes.left.position.x, kIpd, 1e-15);
}

TEST(ScreenRig, OffCentreHeadFollowsKooima) {
    // Head at (0.1, 0.05, 0.5): d = 0.5, n/d = 0.1. Window = screen edges relative to the eye
    // times n/d. Left eye at x = 0.1 - 0.0315 = 0.0685.
    const EyeViews eyes = desk_rig().eyes({0.1, 0.05, 0.5}, kIdentity);
    EXPECT_NEAR(eyes.centre.frustum.left, (-0.3 - 0.1) * 0.1, 1e-15);
    EXPECT_NEAR(eyes.centre.frustum.right, (0.3 - 0.1) * 0.1, 1e-15);
    EXPECT_NEAR(eyes.centre.frustum.bottom, (-0.16875 - 0.05) * 0.1, 1e-15);
    EXPECT_NEAR(eyes.centre.frustum.top, (0.16875 - 0.05) * 0.1, 1e-15);
    EXPECT_NEAR(eyes.left.frustum.left, (-0.3 - 0.0685) * 0.1, 1e-15);
    EXPECT_NEAR(eyes.left.frustum.right, (0.3 - 0.0685) * 0.1, 1e-15);
    EXPECT_NEAR(eyes.right.frustum.left, (-0.3 - 0.1315) * 0.1, 1e-15);
    // The view looks along the screen normal whatever the head's orientation: its rotation is
    // the screen basis (identity here), its translation minus the eye.
    const glm::dvec4 t = eyes.left.view[3];
    EXPECT_NEAR(t.x, -0.0685, 1e-15);
    EXPECT_NEAR(t.y, -0.05, 1e-15);
    EXPECT_NEAR(t.z, -0.5, 1e-15);
}

TEST(ScreenRig, CaveWallFromKooimasCorners) {
    // The left wall of a 3 m CAVE: pa (-1.5, 0, 1.5), pb (-1.5, 0, -1.5), pc (-1.5, 3, 1.5);
    // it faces +x. Eye at (0, 1.7, 0), 1.5 m from the wall.
    Screen wall{{-1.5, 0, 1.5}, {-1.5, 0, -1.5}, {-1.5, 3, 1.5}};
    StereoRig rig = StereoRig::for_screen(wall);
    rig.set_ipd(0);
    rig.set_clip(0.1, 10);
    const Eye e = rig.eyes({0, 1.7, 0}, kIdentity).centre;
    EXPECT_NEAR(e.frustum.left, -1.5 * 0.1 / 1.5, 1e-15);
    EXPECT_NEAR(e.frustum.right, 1.5 * 0.1 / 1.5, 1e-15);
    EXPECT_NEAR(e.frustum.bottom, -1.7 * 0.1 / 1.5, 1e-15);
    EXPECT_NEAR(e.frustum.top, 1.3 * 0.1 / 1.5, 1e-15);
    // The wall's centre lies straight ahead, 1.5 m down -z, 0.2 m below the eye.
    const glm::dvec4 p = e.view * glm::dvec4(-1.5, 1.5, 0, 1);
    EXPECT_NEAR(p.x, 0, 1e-12);
    EXPECT_NEAR(p.y, -0.2, 1e-12);
    EXPECT_NEAR(p.z, -1.5, 1e-12);
}

// Where a world point lands on the physical screen (metres from its centre) for one eye:
// through the eye's real view and projection, NDC mapped onto the screen rectangle.
glm::dvec2 on_screen(const Eye& e, const glm::dvec3& p) {
    const glm::dvec4 clip = e.projection * e.view * glm::dvec4(p, 1.0);
    return {clip.x / clip.w * kW / 2, clip.y / clip.w * kH / 2};
}

TEST(ScreenRig, ScreenParallaxThroughTheMatricesIsIpdTimesOneMinusDOverZ) {
    const EyeViews eyes = desk_rig().eyes({0, 0, kD}, kIdentity);
    for (double z : {0.3, 0.5, 0.65, 1.0, 3.0, 50.0})
        for (const glm::dvec2 xy : {glm::dvec2(0, 0), glm::dvec2(0.05, -0.03), glm::dvec2(-0.2, 0.1)}) {
            const glm::dvec3 p{xy.x, xy.y, kD - z};  // depth z from the eyes
            const glm::dvec2 l = on_screen(eyes.left, p), r = on_screen(eyes.right, p);
            EXPECT_NEAR(r.x - l.x, kIpd * (1 - kD / z), 1e-12) << "z " << z;
            EXPECT_NEAR(r.y - l.y, 0.0, 1e-12) << "vertical parallax at z " << z;
        }
}

TEST(ScreenRig, ConvergenceMovesZeroParallaxToF) {
    for (double f : {0.4, 0.65, 1.2}) {
        StereoRig rig = desk_rig();
        rig.set_convergence(f);
        const EyeViews eyes = rig.eyes({0, 0, kD}, kIdentity);
        for (double z : {0.3, f, 0.9, 4.0}) {
            const glm::dvec3 p{0.02, 0.01, kD - z};
            const glm::dvec2 l = on_screen(eyes.left, p), r = on_screen(eyes.right, p);
            EXPECT_NEAR(r.x - l.x, kIpd * kD * (1 / f - 1 / z), 1e-12) << "F " << f << " z " << z;
            EXPECT_NEAR(r.y - l.y, 0.0, 1e-12);
        }
    }
}

TEST(ScreenRig, SeveralScreensSeenFromOneHead) {
    // The front and left walls of a 3 m CAVE; a point on their shared edge projects onto the
    // same edge of both walls' windows (x = right edge of the left wall, left edge of the front).
    const Screen front{{-1.5, 0, -1.5}, {1.5, 0, -1.5}, {-1.5, 3, -1.5}};
    const Screen left{{-1.5, 0, 1.5}, {-1.5, 0, -1.5}, {-1.5, 3, 1.5}};
    StereoRig rig = StereoRig::for_screens({front, left});
    rig.set_ipd(kIpd);
    rig.set_clip(0.1, 20);
    ASSERT_EQ(rig.screen_count(), 2u);
    const glm::dvec3 head{0.2, 1.6, 0.1};
    const glm::dvec3 corner{-1.5, 1.0, -1.5};
    for (auto name : {EyeName::left, EyeName::right}) {
        const EyeViews f = rig.eyes(head, kIdentity, 0), l = rig.eyes(head, kIdentity, 1);
        const Eye& ef = name == EyeName::left ? f.left : f.right;
        const Eye& el = name == EyeName::left ? l.left : l.right;
        const glm::dvec4 cf = ef.projection * ef.view * glm::dvec4(corner, 1);
        const glm::dvec4 cl = el.projection * el.view * glm::dvec4(corner, 1);
        EXPECT_NEAR(cf.x / cf.w, -1.0, 1e-12);  // left edge of the front wall's image
        EXPECT_NEAR(cl.x / cl.w, 1.0, 1e-12);  // right edge of the left wall's image
        EXPECT_NEAR(cf.y / cf.w, cl.y / cl.w, 1e-12);
        EXPECT_EQ(ef.position, el.position);  // the same eyes, two windows
    }
    EXPECT_THROW(StereoRig::for_screens({}), std::invalid_argument);
}

TEST(ScreenRig, HeadRollTiltsTheEyeAxisButKeepsParallelViews) {
    // Rolled 90 degrees the eyes sit one above the other: all parallax becomes vertical.
    const glm::dquat roll = glm::angleAxis(std::numbers::pi / 2, glm::dvec3(0, 0, 1));
    const EyeViews eyes = desk_rig().eyes({0, 0, kD}, roll);
    EXPECT_NEAR(eyes.left.position.y, -kIpd / 2, 1e-15);
    EXPECT_NEAR(eyes.right.position.y, kIpd / 2, 1e-15);
    const glm::dvec3 p{0, 0, kD - 1.3};
    const glm::dvec2 l = on_screen(eyes.left, p), r = on_screen(eyes.right, p);
    EXPECT_NEAR(r.y - l.y, kIpd * (1 - kD / 1.3), 1e-12);
    EXPECT_NEAR(r.x - l.x, 0.0, 1e-12);
}

TEST(ScreenRig, HeadBehindTheScreenIsFlaggedInvalid) {
    const EyeViews eyes = desk_rig().eyes({0, 0, -0.2}, kIdentity);
    EXPECT_FALSE(eyes.centre.valid);
    EXPECT_TRUE(desk_rig().eyes({0, 0, 0.2}, kIdentity).centre.valid);
}

// OpenXR SDK's xr_linear.h, XrMatrix4x4f_CreateProjection with GRAPHICS_OPENGL (offsetZ =
// nearZ), written out from its definition, column-major.
void xr_projection(double tl, double tr, double tu, double td, double n, double f, double (&m)[16]) {
    const double w = tr - tl, h = tu - td, offset_z = n;
    for (double& x : m) x = 0;
    m[0] = 2 / w;
    m[8] = (tr + tl) / w;
    m[5] = 2 / h;
    m[9] = (tu + td) / h;
    m[10] = -(f + offset_z) / (f - n);
    m[14] = -(f * (n + offset_z)) / (f - n);
    m[11] = -1;
}

TEST(HmdRig, ProjectionIsOpenXrsFormula) {
    auto rad = [](double d) { return d * std::numbers::pi / 180; };
    const FovAngles left{rad(-50), rad(40), rad(45), rad(-48)};
    const FovAngles right{rad(-40), rad(50), rad(45), rad(-48)};
    StereoRig rig = StereoRig::for_hmd(left, right);
    rig.set_ipd(kIpd);
    rig.set_clip(0.05, 100);
    const glm::dquat yaw = glm::angleAxis(rad(30), glm::dvec3(0, 1, 0));
    const EyeViews eyes = rig.eyes({0.2, 1.6, -0.4}, yaw);
    double expected[16];
    xr_projection(std::tan(left.left), std::tan(left.right), std::tan(left.up), std::tan(left.down), 0.05, 100,
                  expected);
    expect_matrix(eyes.left.projection, expected, 1e-12, "left");
    xr_projection(std::tan(right.left), std::tan(right.right), std::tan(right.up), std::tan(right.down), 0.05, 100,
                  expected);
    expect_matrix(eyes.right.projection, expected, 1e-12, "right");
    // Eyes at the head -+ ipd/2 along its rotated x axis: (cos 30, 0, -sin 30) * ipd/2.
    EXPECT_NEAR(eyes.left.position.x, 0.2 - std::cos(rad(30)) * kIpd / 2, 1e-15);
    EXPECT_NEAR(eyes.left.position.z, -0.4 + std::sin(rad(30)) * kIpd / 2, 1e-15);
    // The view takes the eye to the origin and the head's forward to -z.
    const glm::dvec4 ahead = eyes.left.view * glm::dvec4(eyes.left.position + yaw * glm::dvec3(0, 0, -2), 1);
    EXPECT_NEAR(ahead.x, 0, 1e-12);
    EXPECT_NEAR(ahead.y, 0, 1e-12);
    EXPECT_NEAR(ahead.z, -2, 1e-12);
}

}  // namespace
}  // namespace vergence::stereo
