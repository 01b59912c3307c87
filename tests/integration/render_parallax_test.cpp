// Rendered parallax: a small square at a known depth, drawn side by side through the real rig,
// renderer and compositor; the horizontal offset between its images in the two halves equals
// the predicted screen parallax e (1 - D/z) in pixels, within one pixel, with no vertical
// offset.
#include <gtest/gtest.h>

#include <memory>

#include <glm/gtc/matrix_transform.hpp>

#include "runtime/render/compositor.h"
#include "runtime/render/renderer.h"
#include "runtime/scene/shapes.h"
#include "stereo/rig.h"
#include "tests/integration/gl_fixture.h"

namespace vergence::test {
namespace {

using namespace runtime;

struct Centroid {
    double x = 0, y = 0, weight = 0;
};

// Intensity-weighted centre of the bright pixels in columns [x0, x1).
Centroid bright_centroid(const Image& img, int x0, int x1) {
    Centroid c;
    for (int y = 0; y < img.height; ++y)
        for (int x = x0; x < x1; ++x) {
            const double w = img.pixel(x, y)[1];  // green channel: the square is white
            if (w < 128) continue;
            c.x += w * (x - x0 + 0.5);
            c.y += w * (y + 0.5);
            c.weight += w;
        }
    if (c.weight > 0) {
        c.x /= c.weight;
        c.y /= c.weight;
    }
    return c;
}

class RenderedParallax : public GlTest {};

TEST_F(RenderedParallax, OffsetBetweenEyesIsThePredictedParallax) {
    constexpr double kW = 0.6, kH = 0.3375, kD = 0.65, kIpd = 0.063;
    constexpr stereo::Extent kEye{640, 360};
    auto renderer = Renderer::create();
    auto compositor = Compositor::create();
    ASSERT_TRUE(renderer) << renderer.error().message;
    ASSERT_TRUE(compositor) << compositor.error().message;
    stereo::StereoRig rig = stereo::StereoRig::for_screen(stereo::centred_screen(kW, kH));
    rig.set_ipd(kIpd);
    rig.set_clip(0.02, 50);
    const stereo::EyeViews eyes = rig.eyes({0, 0, kD}, glm::dquat(1, 0, 0, 0));
    RenderTarget left(kEye, RenderTarget::Format::linear_with_depth);
    RenderTarget right(kEye, RenderTarget::Format::linear_with_depth);
    const stereo::Extent frame = stereo::composed_extent(stereo::OutputMode::side_by_side, kEye);
    RenderTarget out(frame, RenderTarget::Format::rgba8);

    for (double z : {0.45, 0.65, 1.0, 2.5}) {
        // A square 2 cm across (scaled with depth so it stays a few pixels wide), off-axis.
        Scene scene;
        Material glow;
        glow.ambient = glow.diffuse = glm::vec3(0);
        glow.emissive = glm::vec3(1);
        const double half = 0.01 * z / kD;
        scene.root()
            .add(std::make_unique<Transform>("t", glm::translate(glm::dmat4(1), glm::dvec3(0.04, -0.02, kD - z))))
            ->add(std::make_unique<Shape>("square", std::make_shared<const Mesh>(make_box(half, half, 0.0005)), glow));
        std::vector<DrawItem> items;
        scene.collect(items);
        for (auto [eye, target] : {std::pair{&eyes.left, &left}, std::pair{&eyes.right, &right}}) {
            EyeCamera cam;
            cam.view_from_world = eye->view;
            cam.projection = eye->projection;
            cam.eye_world = eye->position;
            renderer.value()->render(scene, items, cam, *target);
        }
        compositor.value()->compose(stereo::OutputMode::side_by_side, &left, &right, out.framebuffer(), frame);
        const Image img = read_pixels(out.framebuffer(), frame);
        const Centroid l = bright_centroid(img, 0, kEye.width), r = bright_centroid(img, kEye.width, frame.width);
        ASSERT_GT(l.weight, 0) << "square not visible in the left eye at z " << z;
        ASSERT_GT(r.weight, 0) << "square not visible in the right eye at z " << z;
        const double predicted_px = kIpd * (1 - kD / z) / kW * kEye.width;
        EXPECT_NEAR(r.x - l.x, predicted_px, 1.0) << "z " << z;
        EXPECT_NEAR(r.y - l.y, 0.0, 0.5) << "z " << z;
    }
}

}  // namespace
}  // namespace vergence::test
