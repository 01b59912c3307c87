// The OpenXR display path (runtime/display/xr_display.h) against the test runtime: what each
// eye's swapchain image shows at xrEndFrame (the runtime reads it back, VERGENCE_XR_TEST_DUMP)
// is, byte for byte, what the headless renderer draws and composes for the same view: the
// runtime's pose and asymmetric field of view, a single eye composed to sRGB bytes.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>

#include <glm/gtc/matrix_transform.hpp>
#include <nlohmann/json.hpp>

#include "runtime/display/xr_display.h"
#include "runtime/render/compositor.h"
#include "runtime/render/renderer.h"
#include "runtime/scene/scene.h"
#include "runtime/scene/shapes.h"
#include "tests/support/process.h"
#include "tests/support/xr_test_env.h"

namespace vergence::test {
namespace {

using nlohmann::json;

// A lit box and a sphere in front of the configured head (at 1.6 m, looking down -z), and a
// wall whose front face is the plane z = -9.9, filling every view behind them.
std::unique_ptr<runtime::Scene> scene() {
    auto s = std::make_unique<runtime::Scene>();
    s->background = {0.1f, 0.12f, 0.15f};
    s->directional_lights = {{{-0.4f, -0.8f, -0.5f}, {1.0f, 0.97f, 0.9f}}};
    auto* box = s->root().add(std::make_unique<runtime::Transform>(
        "box place", glm::translate(glm::dmat4(1.0), glm::dvec3(-0.2, 1.5, -1.5))));
    runtime::Material red;
    red.ambient = red.diffuse = {0.9f, 0.2f, 0.1f};
    box->add(std::make_unique<runtime::Shape>(
        "box", std::make_shared<const runtime::Mesh>(runtime::make_box(0.2, 0.2, 0.2)), red));
    auto* ball = s->root().add(std::make_unique<runtime::Transform>(
        "ball place", glm::translate(glm::dmat4(1.0), glm::dvec3(0.35, 1.7, -2.5))));
    runtime::Material blue;
    blue.ambient = blue.diffuse = {0.1f, 0.3f, 0.9f};
    ball->add(std::make_unique<runtime::Shape>("ball", std::make_shared<const runtime::Mesh>(runtime::make_sphere(0.3)),
                                               blue));
    auto* wall = s->root().add(std::make_unique<runtime::Transform>(
        "wall place", glm::translate(glm::dmat4(1.0), glm::dvec3(0.0, 1.6, -10.0))));
    runtime::Material grey;
    grey.ambient = grey.diffuse = {0.4f, 0.4f, 0.4f};
    wall->add(std::make_unique<runtime::Shape>(
        "wall", std::make_shared<const runtime::Mesh>(runtime::make_box(30.0, 30.0, 0.1)), grey));
    return s;
}

TEST(XrDisplay, EachEyesImageIsWhatTheHeadlessRendererDrawsForItsView) {
    const std::string dir = scratch_dir("xr_display");
    const json config = {{"exit_after_frames", 2},
                         {"views",
                          {{{"recommended_width", 160}, {"recommended_height", 176}},
                           {{"recommended_width", 160}, {"recommended_height", 176}}}},
                         {"fov", {{-0.9, 0.7, 0.8, -0.6}, {-0.7, 0.9, 0.8, -0.6}}}};
    use_xr_test_runtime(dir, config);
    setenv("VERGENCE_XR_TEST_DUMP", dir.c_str(), 1);

    auto display = runtime::XrDisplay::create({});
    ASSERT_TRUE(display) << display.error().message;
    auto renderer = runtime::Renderer::create();
    ASSERT_TRUE(renderer) << renderer.error().message;
    auto compositor = runtime::Compositor::create();
    ASSERT_TRUE(compositor) << compositor.error().message;
    const auto s = scene();
    std::vector<runtime::DrawItem> items;
    s->collect(items);
    ASSERT_TRUE((*renderer)->prepare(*s, items));

    // The frame loop's part: wait, begin, the views rendered, compose, finish, present.
    // The eyes are the runtime's views through the rig's HMD mode (xr_eyes), tracking space
    // being the runtime's here.
    std::vector<std::vector<runtime::View>> shown;
    for (int i = 0; i < 50 && !(*display)->close_requested(); ++i) {
        const auto t = (*display)->wait_frame();
        if (!t) continue;
        (*display)->begin_frame(*t);
        const stereo::EyeViews eyes = runtime::xr_eyes((*display)->frame().views, glm::dvec3(0.0), 0.02, 200.0);
        const auto views = (*display)->views({glm::dvec3(0.0), glm::dquat(1, 0, 0, 0), eyes});
        for (const runtime::View& v : views) {
            runtime::EyeCamera cam;
            cam.view_from_world = v.eye.view;  // world = tracking here
            cam.projection = v.eye.projection;
            cam.eye_world = v.eye.position;
            (*renderer)->render(*s, items, cam, *v.target);
        }
        shown.emplace_back(views.begin(), views.end());
        (*display)->compose();
        (*display)->finish();
        (*display)->present();
    }
    ASSERT_FALSE((*display)->error()) << (*display)->error()->message;
    ASSERT_EQ(shown.size(), 2u);
    EXPECT_EQ((*display)->session().states().back(), "exiting");

    // Each eye's window on the near plane is its configured field of view (near * tan of each
    // angle, as the float XrFovf holds it), and the eyes sit the runtime's 64 mm apart.
    const double fovs[2][4] = {{-0.9, 0.7, 0.8, -0.6}, {-0.7, 0.9, 0.8, -0.6}};
    for (std::size_t e = 0; e < 2; ++e) {
        const stereo::Frustum& f = shown[0][e].eye.frustum;
        EXPECT_NEAR(f.left, 0.02 * std::tan(double{static_cast<float>(fovs[e][0])}), 1e-12) << "eye " << e;
        EXPECT_NEAR(f.right, 0.02 * std::tan(double{static_cast<float>(fovs[e][1])}), 1e-12) << "eye " << e;
        EXPECT_NEAR(f.top, 0.02 * std::tan(double{static_cast<float>(fovs[e][2])}), 1e-12) << "eye " << e;
        EXPECT_NEAR(f.bottom, 0.02 * std::tan(double{static_cast<float>(fovs[e][3])}), 1e-12) << "eye " << e;
    }
    EXPECT_NEAR(glm::length(shown[0][1].eye.position - shown[0][0].eye.position), 0.064, 1e-6);

    // The reference: the same views drawn into fresh targets and composed as one eye.
    for (std::size_t frame = 0; frame < shown.size(); ++frame) {
        ASSERT_EQ(shown[frame].size(), 2u);
        for (std::size_t e = 0; e < 2; ++e) {
            const runtime::View& v = shown[frame][e];
            const stereo::Extent size{160, 176};
            runtime::RenderTarget eye(size, runtime::RenderTarget::Format::linear_with_depth);
            runtime::RenderTarget out(size, runtime::RenderTarget::Format::rgba8);
            runtime::EyeCamera cam;
            cam.view_from_world = v.eye.view;
            cam.projection = v.eye.projection;
            cam.eye_world = v.eye.position;
            (*renderer)->render(*s, items, cam, eye);
            (*compositor)->compose(stereo::OutputMode::left, &eye, nullptr, out.framebuffer(), size);
            const runtime::Image want = runtime::read_pixels(out.framebuffer(), size);
            const std::string bytes =
                file_text(dir + "/frame_" + std::to_string(frame) + "_view_" + std::to_string(e) + ".rgba");
            const std::string header = "160 176\n";
            ASSERT_EQ(bytes.substr(0, header.size()), header) << "frame " << frame << " eye " << e;
            const std::string got = bytes.substr(header.size());
            ASSERT_EQ(got.size(), want.rgba.size());
            EXPECT_TRUE(std::equal(got.begin(), got.end(), want.rgba.begin(),
                                   [](char a, std::uint8_t b) { return static_cast<std::uint8_t>(a) == b; }))
                << "frame " << frame << " eye " << e << ": the swapchain image differs from the headless render";
            // And the scene is in it: the lit box's red (0.9, 0.2, 0.1) somewhere, not only the
            // grey-blue background.
            bool red = false;
            for (std::size_t p = 0; p + 3 < want.rgba.size(); p += 4)
                red = red || (want.rgba[p] > want.rgba[p + 1] + 60 && want.rgba[p] > want.rgba[p + 2] + 60);
            EXPECT_TRUE(red) << "eye " << e;
        }
    }
    // XR_KHR_composition_layer_depth (the test runtime offers it): each view's depth image is
    // the eye's window depth, with the clip planes it was drawn with. Where the wall is seen (a
    // corner) the depth of a plane 9.9 m ahead: f (d - n) / ((f - n) d) for OpenGL's
    // projection and depth range [0, 1]; the box and the ball are nearer.
    for (int e = 0; e < 2; ++e) {
        const std::string bytes = file_text(dir + "/frame_1_view_" + std::to_string(e) + ".depth");
        const std::size_t eol = bytes.find('\n');
        ASSERT_NE(eol, std::string::npos) << "no depth image for view " << e;
        std::istringstream header(bytes.substr(0, eol));
        int w = 0, h = 0;
        double near_z = 0, far_z = 0;
        header >> w >> h >> near_z >> far_z;
        ASSERT_EQ(w, 160);
        ASSERT_EQ(h, 176);
        EXPECT_NEAR(near_z, 0.02, 1e-7);
        EXPECT_NEAR(far_z, 200.0, 1e-4);
        ASSERT_EQ(bytes.size() - eol - 1, std::size_t{160} * 176 * sizeof(float));
        std::vector<float> z(std::size_t{160} * 176);
        std::memcpy(z.data(), bytes.data() + eol + 1, z.size() * sizeof(float));
        const double n = 0.02, f = 200.0, d = 9.9;
        const double wall = f * (d - n) / ((f - n) * d);
        EXPECT_NEAR(z[2 * 160 + 2], wall, 2e-6) << "view " << e << " top-left corner";
        EXPECT_NEAR(z[173 * 160 + 157], wall, 2e-6) << "view " << e << " bottom-right corner";
        // The ball's nearest point is at most 2.5 - 0.3 = 2.2 m ahead.
        const double ball = f * (2.2 - n) / ((f - n) * 2.2);
        EXPECT_LT(*std::min_element(z.begin(), z.end()), ball + 1e-6) << "view " << e;
    }
    // The two eyes see differently (each its own pose and field of view).
    EXPECT_NE(file_text(dir + "/frame_0_view_0.rgba"), file_text(dir + "/frame_0_view_1.rgba"));
    // The renderer and compositor go before the display, whose GL context they live in.
    for (const char* v : {"XR_RUNTIME_JSON", "VERGENCE_XR_TEST_CONFIG", "VERGENCE_XR_TEST_DUMP"}) unsetenv(v);
}

}  // namespace
}  // namespace vergence::test
