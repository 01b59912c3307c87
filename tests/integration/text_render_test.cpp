// A rendered text label covers the pixels its layout box projects to: the box FreeType's
// glyph metrics give (make_label's width and height), drawn on a quad facing the eye, must
// match the bounding box of the pixels the label changed within a pixel and a half.
#include <gtest/gtest.h>

#include <glm/gtc/matrix_transform.hpp>

#include "runtime/effects/text.h"
#include "runtime/render/compositor.h"
#include "runtime/render/renderer.h"
#include "tests/integration/gl_fixture.h"

namespace vergence::test {
namespace {

using namespace runtime;

class Text : public GlTest {};

TEST_F(Text, ARenderedLabelFillsItsLayoutBox) {
    for (const char* text : {"Vergence", "x", "Axis 42"}) {
        LabelStyle style;
        style.em = 1.0;
        style.color = {1, 1, 1};
        auto label = make_label(text, style);
        ASSERT_TRUE(label) << label.error().message;
        EXPECT_GT(label->width, 0);
        EXPECT_GT(label->height, 0);
        Scene scene;
        scene.background = {0, 0, 0};
        add_label(*scene.root().add(
                      std::make_unique<Transform>("at", glm::translate(glm::dmat4(1), glm::dvec3(0.3, -0.2, -6)))),
                  text, *label);
        constexpr stereo::Extent kSize{400, 200};
        auto renderer = Renderer::create();
        auto compositor = Compositor::create();
        ASSERT_TRUE(renderer && compositor);
        RenderTarget eye(kSize, RenderTarget::Format::linear_with_depth);
        RenderTarget out(kSize, RenderTarget::Format::rgba8);
        std::vector<DrawItem> items;
        scene.collect(items);
        EyeCamera cam;
        const double fovy = 0.6, aspect = 2.0;
        cam.projection = glm::perspective(fovy, aspect, 0.1, 100.0);
        renderer.value()->render(scene, items, cam, eye);
        compositor.value()->compose(stereo::OutputMode::left, &eye, nullptr, out.framebuffer(), kSize);
        const Image img = read_pixels(out.framebuffer(), kSize);
        // Pixels at least a quarter covered (sRGB 137 of white over black).
        int x0 = kSize.width, x1 = -1, y0 = kSize.height, y1 = -1;
        for (int y = 0; y < kSize.height; ++y)
            for (int x = 0; x < kSize.width; ++x)
                if (img.pixel(x, y)[0] >= 137) {
                    x0 = std::min(x0, x), x1 = std::max(x1, x), y0 = std::min(y0, y), y1 = std::max(y1, y);
                }
        ASSERT_GE(x1, 0) << text << ": nothing drawn";
        // The layout box projected: at depth 6, a unit is (height / 2) / (6 tan(fovy / 2))
        // pixels; x right from the centre, rows down from the top.
        const double ppu = kSize.height / 2.0 / (6 * std::tan(fovy / 2));
        const double cx = kSize.width / 2.0 + 0.3 * ppu, cy = kSize.height / 2.0 + 0.2 * ppu;
        const double bx0 = cx - label->width / 2 * ppu, bx1 = cx + label->width / 2 * ppu;
        const double by0 = cy - label->height / 2 * ppu, by1 = cy + label->height / 2 * ppu;
        // Pixel x covers [x, x + 1): the box's edges fall within the outermost pixels.
        EXPECT_NEAR(x0, bx0, 1.5) << text;
        EXPECT_NEAR(x1 + 1, bx1, 1.5) << text;
        EXPECT_NEAR(y0, by0, 1.5) << text;
        EXPECT_NEAR(y1 + 1, by1, 1.5) << text;
    }
}

TEST_F(Text, BadFontsAndTextSayWhy) {
    LabelStyle style;
    style.font = "/nonexistent/font.ttf";
    auto l = make_label("x", style);
    ASSERT_FALSE(l);
    EXPECT_NE(l.error().message.find("/nonexistent/font.ttf: cannot open the font"), std::string::npos);
    EXPECT_FALSE(make_label(""));
    EXPECT_FALSE(make_label("   "));  // nothing visible
}

}  // namespace
}  // namespace vergence::test
