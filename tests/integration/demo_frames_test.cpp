// Demo frames checked for what they show, with expected values computed here from the scene's
// definition and the published formulas, never from the renderer's output: the pick scene's
// objects at the pixels Kooima's projection puts them, in the colours the Java 3D lighting
// equation gives them; the anaglyph's channels against the eye images of the same run (plain
// red-cyan exactly, Dubois's through his published matrices); and the share of background pixels
// within the range the objects' projected sizes allow. Label render: without a headless
// OpenGL context the tests skip, saying why.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <string>

#include <glm/glm.hpp>

#include "runtime/render/gl_context.h"
#include "runtime/render/image.h"
#include "tests/support/process.h"

namespace vergence::test {
namespace {

// ---- the pick scene, as sims/scenes/interaction_scenes.cpp builds it (lit_scene, build_pick) ----
constexpr double kUnitsPerMetre = 10.0;  // demo.platform.world_units_per_metre
const glm::dvec3 kBackground{0.12, 0.13, 0.16};  // linear RGB
constexpr double kAmbientLight = 0.25;
const glm::dvec3 kLightTravels{-0.4, -0.8, -0.5};
const glm::dvec3 kLightColour{1.0, 0.97, 0.9};
constexpr double kSpecular = 0.4, kShininess = 48.0;  // shiny(): specular 0.4, exponent 48
struct Box {
    glm::dvec3 centre, half;  // world units
};
// The cube (half-extent 0.4) at (-1.5, -0.75, 0), yellow; the sphere (radius 0.5) at
// (1.5, -0.65, 0), blue; the cone (radius 0.4, height 1) at (0, -0.65, -0.9); the table top
// (half-extents 3, 0.1, 0.9) at (0, -1.3, -0.4).
const Box kCube{{-1.5, -0.75, 0}, {0.4, 0.4, 0.4}};
const glm::dvec3 kCubeColour{0.95, 0.75, 0.2};
const Box kSphere{{1.5, -0.65, 0}, {0.5, 0.5, 0.5}};
const glm::dvec3 kSphereColour{0.2, 0.5, 0.95};
const Box kCone{{0, -0.65, -0.9}, {0.4, 0.5, 0.4}};
const Box kTable{{0, -1.3, -0.4}, {3.0, 0.1, 0.9}};

// ---- the viewing: the default screen for 192x108 eyes, a still head, a wide IPD ----
constexpr int kWidth = 192, kHeight = 108;
constexpr double kScreenW = 0.6, kScreenH = 0.6 * kHeight / kWidth, kScreenD = 0.65;  // README: --screen default
constexpr double kIpd = 0.2;  // --ipd 200: parallax of several pixels

// IEC 61966-2-1 sRGB encoding of a linear value, as a byte.
int srgb_byte(double linear) {
    const double c = std::clamp(linear, 0.0, 1.0);
    const double e = c <= 0.0031308 ? 12.92 * c : 1.055 * std::pow(c, 1 / 2.4) - 0.055;
    return static_cast<int>(std::lround(e * 255));
}
double srgb_linear(double byte) {
    const double e = byte / 255.0;
    return e <= 0.04045 ? e / 12.92 : std::pow((e + 0.055) / 1.055, 2.4);
}

// Kooima's projection for a screen in the plane z = 0 centred at the origin (tracking metres):
// a point lands where the line from the eye through it meets the screen; the screen's
// rectangle is the image. Returns (column, row) in pixels, rows from the top.
glm::dvec2 pixel_of(const glm::dvec3& world, double eye_x) {
    const glm::dvec3 p = world / kUnitsPerMetre;
    const glm::dvec3 eye{eye_x, 0, kScreenD};
    const double t = eye.z / (eye.z - p.z);
    const double sx = eye.x + (p.x - eye.x) * t, sy = eye.y + (p.y - eye.y) * t;
    return {(sx + kScreenW / 2) / kScreenW * kWidth, (kScreenH / 2 - sy) / kScreenH * kHeight};
}

// The Java 3D lighting equation (ambient, and a directional light's diffuse and Blinn-Phong
// specular terms) for a surface point of `colour` with normal `n`, seen from the eye.
glm::dvec3 lit(const glm::dvec3& colour, const glm::dvec3& point, const glm::dvec3& n, double eye_x) {
    const glm::dvec3 l = -glm::normalize(kLightTravels);
    const glm::dvec3 v = glm::normalize(glm::dvec3(eye_x, 0, kScreenD) * kUnitsPerMetre - point);
    const double nl = std::max(glm::dot(n, l), 0.0);
    const double spec = nl > 0 ? std::pow(std::max(glm::dot(n, glm::normalize(l + v)), 0.0), kShininess) : 0.0;
    return colour * kAmbientLight + kLightColour * (colour * nl + kSpecular * spec);
}

struct Rgb {
    int r, g, b;
};
Rgb at(const runtime::Image& img, int x, int y) {
    const std::uint8_t* p = &img.rgba[(static_cast<std::size_t>(y) * img.width + x) * 4];
    return {p[0], p[1], p[2]};
}
Rgb at(const runtime::Image& img, const glm::dvec2& px) {
    return at(img, static_cast<int>(std::floor(px.x)), static_cast<int>(std::floor(px.y)));
}
bool operator==(const Rgb& a, const Rgb& b) { return a.r == b.r && a.g == b.g && a.b == b.b; }
void expect_near(const Rgb& got, const glm::dvec3& linear, int tolerance, const std::string& what) {
    EXPECT_NEAR(got.r, srgb_byte(linear.r), tolerance) << what;
    EXPECT_NEAR(got.g, srgb_byte(linear.g), tolerance) << what;
    EXPECT_NEAR(got.b, srgb_byte(linear.b), tolerance) << what;
}
const Rgb kBackgroundBytes{srgb_byte(kBackground.r), srgb_byte(kBackground.g), srgb_byte(kBackground.b)};

struct Frames {
    runtime::Image frame, left, right;
};

class DemoFrames : public ::testing::Test {
protected:
    void SetUp() override {
        auto ctx = runtime::create_headless_context();
        if (!ctx) GTEST_SKIP() << "no headless OpenGL context: " << ctx.error().message;
    }
    // One frame of the pick scene in `mode`, with the eye images of the same run. The folder
    // is the test's own: ctest runs these tests side by side, and a run replaces the folder
    // it writes.
    static Frames run(const std::string& mode) {
        const std::string test = ::testing::UnitTest::GetInstance()->current_test_info()->name();
        const std::string dir = scratch_dir("demo_frames_" + test + "_" + mode);
        const auto r = run_process({vergence_binary(), "demo", "pick", "--headless", "--stereo", mode, "--save-eyes",
                                    "--frames", "1", "--size", std::to_string(kWidth) + "x" + std::to_string(kHeight),
                                    "--tracker", "sim:still", "--ipd", std::to_string(kIpd * 1000), "--out", dir});
        EXPECT_EQ(r.exit_code, 0) << r.err;
        Frames f;
        for (auto [img, name] :
             {std::pair{&f.frame, "frame"}, std::pair{&f.left, "left"}, std::pair{&f.right, "right"}}) {
            auto read = runtime::read_png(dir + "/" + name + "_00000.png");
            EXPECT_TRUE(read) << read.error().message;
            if (read) *img = std::move(*read);
        }
        return f;
    }
};

// The cube's and the sphere's front points appear where the projection puts them, in the
// colours the lighting equation gives them; a corner of the sky is the background.
TEST_F(DemoFrames, KnownObjectsAtTheirProjectedPixelsInTheirColours) {
    const Frames f = run("anaglyph-plain");
    ASSERT_EQ(f.left.width, kWidth);
    ASSERT_EQ(f.left.height, kHeight);
    const glm::dvec3 cube_front = kCube.centre + glm::dvec3(0, 0, kCube.half.z);
    const glm::dvec3 sphere_front = kSphere.centre + glm::dvec3(0, 0, kSphere.half.z);
    for (const auto& [img, eye_x, name] :
         {std::tuple{&f.left, -kIpd / 2, "left"}, std::tuple{&f.right, kIpd / 2, "right"}}) {
        SCOPED_TRACE(name);
        EXPECT_EQ(at(*img, 0, 0), kBackgroundBytes);
        EXPECT_EQ(at(*img, kWidth - 1, 0), kBackgroundBytes);
        // E.g. the left eye: the cube's face centre at column 46.95, row 79.57, lit
        // (0.701, 0.542, 0.138) linear, about (218, 194, 104) in sRGB.
        const glm::dvec3 cube = lit(kCubeColour, cube_front, {0, 0, 1}, eye_x);
        expect_near(at(*img, pixel_of(cube_front, eye_x)), cube, 2, "cube");
        // A flat face: its neighbours a pixel and a half away have the same colour.
        expect_near(at(*img, pixel_of(cube_front, eye_x) + glm::dvec2(1.5, -1.5)), cube, 2, "cube, beside");
        // The sphere's normal tilts across a pixel (its radius is 16 pixels): a wider tolerance.
        expect_near(at(*img, pixel_of(sphere_front, eye_x)), lit(kSphereColour, sphere_front, {0, 0, 1}, eye_x), 5,
                    "sphere");
    }
    // Parallax: the cube stands 4 cm in front of the screen, so the left eye sees it further
    // right, by e (D / (D - z) - 1) = 0.2 m x 0.0656 = 4.2 pixels.
    const double shift = pixel_of(cube_front, -kIpd / 2).x - pixel_of(cube_front, kIpd / 2).x;
    EXPECT_NEAR(shift, kIpd * (kScreenD / (kScreenD - 0.04) - 1) / kScreenW * kWidth, 1e-9);
    EXPECT_GT(shift, 4.0);
}

// Plain red-cyan: the frame's red is the left eye's, its green and blue the right eye's, at
// every pixel; where only one eye sees an object, the channels part.
TEST_F(DemoFrames, PlainAnaglyphTakesRedFromTheLeftAndCyanFromTheRight) {
    const Frames f = run("anaglyph-plain");
    ASSERT_EQ(f.frame.width, kWidth);
    int left_only = 0, right_only = 0;
    for (int y = 0; y < kHeight; ++y)
        for (int x = 0; x < kWidth; ++x) {
            const Rgb a = at(f.frame, x, y), l = at(f.left, x, y), r = at(f.right, x, y);
            ASSERT_EQ(a.r, l.r) << x << "," << y;
            ASSERT_EQ(a.g, r.g) << x << "," << y;
            ASSERT_EQ(a.b, r.b) << x << "," << y;
            const bool left_bg = l == kBackgroundBytes, right_bg = r == kBackgroundBytes;
            if (!left_bg && right_bg) {
                ++left_only;  // red from the object, green and blue from the background
                EXPECT_EQ(a.g, kBackgroundBytes.g);
                EXPECT_EQ(a.b, kBackgroundBytes.b);
            }
            if (left_bg && !right_bg) {
                ++right_only;
                EXPECT_EQ(a.r, kBackgroundBytes.r);
            }
        }
    // Each object's silhouette leaves a sliver of its parallax (4 to 8 pixels) seen by one eye.
    EXPECT_GT(left_only, 4 * 20);
    EXPECT_GT(right_only, 4 * 20);
}

// Dubois's least-squares red-cyan anaglyph on linear RGB: each pixel is M_left * left +
// M_right * right, clamped. The matrices as Dubois published them in "Conversion of a stereo
// pair to anaglyph with the least-squares projection method" (March 2009), to three decimals
// (Dolphin's Anaglyph/dubois.glsl and Camera3D's AnaglyphConstants quote the same).
TEST_F(DemoFrames, DuboisAnaglyphFollowsThePublishedMatrices) {
    const Frames f = run("anaglyph");
    ASSERT_EQ(f.frame.width, kWidth);
    // Rows: the output's red, green, blue.
    constexpr double kLeft[3][3] = {{0.437, 0.449, 0.164}, {-0.062, -0.062, -0.024}, {-0.048, -0.050, -0.017}};
    constexpr double kRight[3][3] = {{-0.011, -0.032, -0.007}, {0.377, 0.761, 0.009}, {-0.026, -0.093, 1.234}};
    // The eye images are 8-bit sRGB; the compositor mixed the values they were rounded from,
    // each within half a step of its byte, and a 255 from anything at 1 or more (a highlight
    // brighter than white). So each output lies between the mix of the inputs' lower and upper
    // ends (per coefficient's sign), rounded, give or take one for the shader's arithmetic.
    auto input = [](int byte, bool upper) {
        if (upper && byte == 255) return std::numeric_limits<double>::infinity();
        return srgb_linear(std::clamp(byte + (upper ? 0.5 : -0.5), 0.0, 255.0));
    };
    int outside = 0;
    for (int y = 0; y < kHeight; ++y)
        for (int x = 0; x < kWidth; ++x) {
            const Rgb l = at(f.left, x, y), r = at(f.right, x, y), a = at(f.frame, x, y);
            const int in_l[3] = {l.r, l.g, l.b}, in_r[3] = {r.r, r.g, r.b}, got[3] = {a.r, a.g, a.b};
            for (int c = 0; c < 3; ++c) {
                double lo = 0, hi = 0;
                for (int k = 0; k < 3; ++k) {
                    lo +=
                        kLeft[c][k] * input(in_l[k], kLeft[c][k] < 0) + kRight[c][k] * input(in_r[k], kRight[c][k] < 0);
                    hi +=
                        kLeft[c][k] * input(in_l[k], kLeft[c][k] > 0) + kRight[c][k] * input(in_r[k], kRight[c][k] > 0);
                }
                if (got[c] < srgb_byte(lo) - 1 || got[c] > srgb_byte(hi) + 1) {
                    if (++outside <= 5)
                        ADD_FAILURE() << "pixel " << x << "," << y << " channel " << c << ": " << got[c]
                                      << ", expected " << srgb_byte(lo) << ".." << srgb_byte(hi);
                }
            }
        }
    EXPECT_EQ(outside, 0);
}

// The share of background pixels in each eye lies between what the objects' projected
// bounding boxes leave at least and what their unoccluded front faces leave at most.
TEST_F(DemoFrames, BackgroundShareFollowsTheProjectedSizes) {
    const Frames f = run("anaglyph-plain");
    ASSERT_EQ(f.left.width, kWidth);
    for (const auto& [img, eye_x, name] :
         {std::tuple{&f.left, -kIpd / 2, "left"}, std::tuple{&f.right, kIpd / 2, "right"}}) {
        SCOPED_TRACE(name);
        // At most: every pixel a projected bounding box touches (the eight corners' extremes).
        double covered_at_most = 0;
        for (const Box& b : {kCube, kSphere, kCone, kTable}) {
            glm::dvec2 lo{1e9}, hi{-1e9};
            for (int c = 0; c < 8; ++c) {
                const glm::dvec3 corner =
                    b.centre + b.half * glm::dvec3(c & 1 ? 1 : -1, c & 2 ? 1 : -1, c & 4 ? 1 : -1);
                lo = glm::min(lo, pixel_of(corner, eye_x));
                hi = glm::max(hi, pixel_of(corner, eye_x));
            }
            const double w =
                std::clamp(std::ceil(hi.x), 0.0, double(kWidth)) - std::clamp(std::floor(lo.x), 0.0, double(kWidth));
            const double h =
                std::clamp(std::ceil(hi.y), 0.0, double(kHeight)) - std::clamp(std::floor(lo.y), 0.0, double(kHeight));
            covered_at_most += w * h;
        }
        // At least: the pixels wholly inside two faces nothing stands in front of, the
        // table's front edge (full width) and the cube's front face (they do not overlap).
        auto inside = [&](const glm::dvec3& a, const glm::dvec3& b) {
            const glm::dvec2 p = pixel_of(a, eye_x), q = pixel_of(b, eye_x);
            const double w = std::max(0.0, std::min(std::floor(std::max(p.x, q.x)), double(kWidth)) -
                                               std::max(std::ceil(std::min(p.x, q.x)), 0.0));
            const double h = std::max(0.0, std::floor(std::max(p.y, q.y)) - std::ceil(std::min(p.y, q.y)));
            return w * h;
        };
        const double front_z = kTable.centre.z + kTable.half.z, cube_z = kCube.centre.z + kCube.half.z;
        const double covered_at_least = inside({-kTable.half.x, kTable.centre.y - kTable.half.y, front_z},
                                               {kTable.half.x, kTable.centre.y + kTable.half.y, front_z}) +
                                        inside(kCube.centre - kCube.half + glm::dvec3(0, 0, 2 * kCube.half.z),
                                               {kCube.centre.x + kCube.half.x, kCube.centre.y + kCube.half.y, cube_z});
        ASSERT_GT(covered_at_least, 1500);  // 6 rows of 192 and 26 x 26, by hand
        int background = 0;
        for (int y = 0; y < kHeight; ++y)
            for (int x = 0; x < kWidth; ++x) background += at(*img, x, y) == kBackgroundBytes;
        const double total = kWidth * kHeight;
        EXPECT_GE(background / total, 1 - covered_at_most / total);
        EXPECT_LE(background / total, 1 - covered_at_least / total);
    }
}

}  // namespace
}  // namespace vergence::test
