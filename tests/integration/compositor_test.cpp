// Every output mode composes known eye images as its definition says, pixel by pixel:
// layouts that move pixels reproduce them exactly; anaglyphs follow the published matrices
// on linear RGB (sRGB transfer functions of IEC 61966-2-1), within one step of rounding.
// Eye images are half floats, so a byte decoded into one comes back within rounding.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>

#include "runtime/render/compositor.h"
#include "tests/integration/gl_fixture.h"

namespace vergence::test {
namespace {

using runtime::Image;
using runtime::RenderTarget;
using stereo::Extent;
using stereo::OutputMode;

constexpr Extent kEye{64, 48};

// Eye image bytes as functions of (x, row from the top).
std::array<std::uint8_t, 3> left_px(int x, int r) {
    return {static_cast<std::uint8_t>(x * 4), static_cast<std::uint8_t>(r * 5), static_cast<std::uint8_t>((x + r) * 2)};
}
std::array<std::uint8_t, 3> right_px(int x, int r) {
    return {static_cast<std::uint8_t>(255 - r * 5), static_cast<std::uint8_t>(200 - x),
            static_cast<std::uint8_t>(x * 3 + r)};
}

double to_linear(std::uint8_t b) {
    const double c = b / 255.0;
    return c <= 0.04045 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4);
}
double to_srgb_byte(double c) {
    c = std::clamp(c, 0.0, 1.0);
    const double e = c <= 0.0031308 ? 12.92 * c : 1.055 * std::pow(c, 1 / 2.4) - 0.055;
    return e * 255.0;
}

// Eye images hold linear colour: store the patterns' bytes decoded, as floats.
void upload(const RenderTarget& t, std::array<std::uint8_t, 3> (*f)(int, int)) {
    std::vector<float> px(static_cast<std::size_t>(kEye.width) * kEye.height * 4);
    for (int y = 0; y < kEye.height; ++y)  // GL rows run bottom up
        for (int x = 0; x < kEye.width; ++x) {
            const auto c = f(x, kEye.height - 1 - y);
            float* p = &px[(static_cast<std::size_t>(y) * kEye.width + x) * 4];
            for (int k = 0; k < 3; ++k) p[k] = static_cast<float>(to_linear(c[k]));
            p[3] = 1;
        }
    glBindTexture(GL_TEXTURE_2D, t.texture());
    glTexSubImage2D(GL_TEXTURE_2D, 0, 0, 0, kEye.width, kEye.height, GL_RGBA, GL_FLOAT, px.data());
}

class Compose : public GlTest {
protected:
    void SetUp() override {
        GlTest::SetUp();
        if (IsSkipped()) return;
        auto c = runtime::Compositor::create();
        ASSERT_TRUE(c) << c.error().message;
        compositor_ = std::move(*c);
        left_ = std::make_unique<RenderTarget>(kEye, RenderTarget::Format::linear_with_depth);
        right_ = std::make_unique<RenderTarget>(kEye, RenderTarget::Format::linear_with_depth);
        upload(*left_, left_px);
        upload(*right_, right_px);
    }
    Image compose(OutputMode m) {
        const Extent size = stereo::composed_extent(m, kEye);
        RenderTarget out(size, RenderTarget::Format::rgba8);
        const bool one = !stereo::eyes_needed(m).left || !stereo::eyes_needed(m).right;
        const RenderTarget* first = m == OutputMode::right ? right_.get() : left_.get();
        compositor_->compose(m, first, one ? nullptr : right_.get(), out.framebuffer(), size);
        return runtime::read_pixels(out.framebuffer(), size);
    }
    static void expect_px(const Image& img, int x, int r, std::array<std::uint8_t, 3> want, const char* what) {
        const std::uint8_t* p = img.pixel(x, r);
        ASSERT_TRUE(p[0] == want[0] && p[1] == want[1] && p[2] == want[2])
            << what << " at (" << x << ", " << r << "): got " << int(p[0]) << "," << int(p[1]) << "," << int(p[2])
            << " want " << int(want[0]) << "," << int(want[1]) << "," << int(want[2]);
    }
    std::unique_ptr<runtime::Compositor> compositor_;
    std::unique_ptr<RenderTarget> left_, right_;
};

TEST_F(Compose, SingleEyeModesCopyExactly) {
    const Image l = compose(OutputMode::left), r = compose(OutputMode::right);
    for (int y = 0; y < kEye.height; ++y)
        for (int x = 0; x < kEye.width; ++x) {
            expect_px(l, x, y, left_px(x, y), "left");
            expect_px(r, x, y, right_px(x, y), "right");
        }
}

TEST_F(Compose, SideBySideAndTopBottom) {
    const Image sbs = compose(OutputMode::side_by_side), tb = compose(OutputMode::top_bottom);
    ASSERT_EQ(sbs.width, 2 * kEye.width);
    ASSERT_EQ(tb.height, 2 * kEye.height);
    for (int y = 0; y < kEye.height; ++y)
        for (int x = 0; x < kEye.width; ++x) {
            expect_px(sbs, x, y, left_px(x, y), "sbs left half");
            expect_px(sbs, x + kEye.width, y, right_px(x, y), "sbs right half");
            expect_px(tb, x, y, left_px(x, y), "top half");
            expect_px(tb, x, y + kEye.height, right_px(x, y), "bottom half");
        }
}

TEST_F(Compose, InterlacedAndCheckerboard) {
    const Image rows = compose(OutputMode::row_interlaced), cols = compose(OutputMode::column_interlaced),
                check = compose(OutputMode::checkerboard);
    for (int y = 0; y < kEye.height; ++y)
        for (int x = 0; x < kEye.width; ++x) {
            expect_px(rows, x, y, y % 2 == 0 ? left_px(x, y) : right_px(x, y), "rows");
            expect_px(cols, x, y, x % 2 == 0 ? left_px(x, y) : right_px(x, y), "columns");
            expect_px(check, x, y, (x + y) % 2 == 0 ? left_px(x, y) : right_px(x, y), "checkerboard");
        }
}

TEST_F(Compose, HalfModesAverageNeighbouringTexelsInLinearLight) {
    const Image sbs = compose(OutputMode::side_by_side_half), tb = compose(OutputMode::top_bottom_half);
    ASSERT_EQ(sbs.width, kEye.width);
    int worst = 0;
    auto check = [&worst](std::uint8_t got, double linear) {
        worst = std::max(worst, std::abs(int(got) - int(std::lround(to_srgb_byte(linear)))));
    };
    // Side by side: output pixel x of the left half samples the eye at 2x + 1, halfway
    // between texels 2x and 2x + 1, so it is their average in linear light.
    for (int y = 0; y < kEye.height; ++y)
        for (int x = 0; x < kEye.width / 2; ++x)
            for (int c = 0; c < 3; ++c) {
                check(sbs.pixel(x, y)[c], (to_linear(left_px(2 * x, y)[c]) + to_linear(left_px(2 * x + 1, y)[c])) / 2);
                check(sbs.pixel(x + kEye.width / 2, y)[c],
                      (to_linear(right_px(2 * x, y)[c]) + to_linear(right_px(2 * x + 1, y)[c])) / 2);
            }
    // Top-bottom: row r of each half averages eye rows 2r and 2r + 1.
    for (int y = 0; y < kEye.height / 2; ++y)
        for (int x = 0; x < kEye.width; ++x)
            for (int c = 0; c < 3; ++c) {
                check(tb.pixel(x, y)[c], (to_linear(left_px(x, 2 * y)[c]) + to_linear(left_px(x, 2 * y + 1)[c])) / 2);
                check(tb.pixel(x, y + kEye.height / 2)[c],
                      (to_linear(right_px(x, 2 * y)[c]) + to_linear(right_px(x, 2 * y + 1)[c])) / 2);
            }
    EXPECT_LE(worst, 1);
}

TEST_F(Compose, DuboisAnaglyphOnLinearRgb) {
    const Image a = compose(OutputMode::anaglyph);
    // Dubois (2009) red-cyan least-squares matrices, rows as published.
    const double ml[3][3] = {{0.437, 0.449, 0.164}, {-0.062, -0.062, -0.024}, {-0.048, -0.050, -0.017}};
    const double mr[3][3] = {{-0.011, -0.032, -0.007}, {0.377, 0.761, 0.009}, {-0.026, -0.093, 1.234}};
    // Tolerance: one level (half-float storage and float arithmetic, then rounding).
    int bad = 0;
    for (int y = 0; y < kEye.height; ++y)
        for (int x = 0; x < kEye.width; ++x) {
            const auto l = left_px(x, y), r = right_px(x, y);
            for (int c = 0; c < 3; ++c) {
                double v = 0;
                for (int k = 0; k < 3; ++k) v += ml[c][k] * to_linear(l[k]) + mr[c][k] * to_linear(r[k]);
                const std::uint8_t got = a.pixel(x, y)[c];
                if (std::abs(got - to_srgb_byte(v)) > 1.0 && ++bad < 5)
                    ADD_FAILURE() << "(" << x << ", " << y << ") channel " << c << ": got " << int(got) << ", want "
                                  << to_srgb_byte(v) << " (linear " << v << ")";
            }
        }
    EXPECT_EQ(bad, 0);
}

TEST_F(Compose, PlainAnaglyphTakesRedLeftAndGreenBlueRight) {
    const Image a = compose(OutputMode::anaglyph_plain);
    int worst = 0;
    for (int y = 0; y < kEye.height; ++y)
        for (int x = 0; x < kEye.width; ++x) {
            const std::uint8_t* p = a.pixel(x, y);
            worst = std::max({worst, std::abs(p[0] - left_px(x, y)[0]), std::abs(p[1] - right_px(x, y)[1]),
                              std::abs(p[2] - right_px(x, y)[2])});
        }
    EXPECT_LE(worst, 1);
}

}  // namespace
}  // namespace vergence::test
