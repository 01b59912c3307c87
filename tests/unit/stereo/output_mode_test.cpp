#include <gtest/gtest.h>

#include <array>

#include "stereo/output_mode.h"

namespace vergence::stereo {
namespace {

TEST(OutputMode, NamesRoundTripAndUnknownNamesFail) {
    for (OutputMode m : all_output_modes()) EXPECT_EQ(parse_output_mode(mode_name(m)), m);
    EXPECT_FALSE(parse_output_mode("sbs"));
    EXPECT_FALSE(parse_output_mode(""));
    EXPECT_EQ(all_output_modes().size(), 13u);
}

TEST(OutputMode, ComposedFrameSizes) {
    const Extent eye{640, 360};
    EXPECT_EQ(composed_extent(OutputMode::side_by_side, eye), (Extent{1280, 360}));
    EXPECT_EQ(composed_extent(OutputMode::side_by_side_half, eye), eye);
    EXPECT_EQ(composed_extent(OutputMode::top_bottom, eye), (Extent{640, 720}));
    EXPECT_EQ(composed_extent(OutputMode::top_bottom_half, eye), eye);
    EXPECT_EQ(composed_extent(OutputMode::anaglyph, eye), eye);
    EXPECT_EQ(composed_extent(OutputMode::checkerboard, eye), eye);
}

TEST(OutputMode, EyesNeeded) {
    EXPECT_TRUE(eyes_needed(OutputMode::anaglyph).left && eyes_needed(OutputMode::anaglyph).right);
    EXPECT_FALSE(eyes_needed(OutputMode::left).right);
    EXPECT_FALSE(eyes_needed(OutputMode::right).left);
    const EyesNeeded mono = eyes_needed(OutputMode::mono);
    EXPECT_TRUE(mono.centre && !mono.left && !mono.right);
}

TEST(OutputMode, CyclingVisitsEveryModeButQuadBuffer) {
    OutputMode m = OutputMode::side_by_side;
    int steps = 0;
    do {
        m = next_output_mode(m);
        EXPECT_NE(m, OutputMode::quad_buffer);
        ++steps;
    } while (m != OutputMode::side_by_side);
    EXPECT_EQ(steps, 12);
    EXPECT_EQ(next_output_mode(OutputMode::mono), OutputMode::side_by_side);
}

// Every constant of both matrices, row by row (out = L * left + R * right, row-major), as
// Eric Dubois published them for red-cyan glasses: "Conversion of a stereo pair to anaglyph
// with the least-squares projection method", March 2009, and his page
// www.site.uottawa.ca/~edubois/anaglyph/ (LeastSquaresHowToPhotoshop.pdf). Two peers carry
// the same numbers: dolphin-emu's Data/Sys/Shaders/Stereoscopy/Anaglyph/dubois.glsl (citing
// the paper) and hx2A/Camera3D's AnaglyphConstants.java (in thousandths).
TEST(OutputMode, DuboisMatricesAsPublished) {
    constexpr std::array<float, 9> left = {
        0.437f,  0.449f,  0.164f,  // red out of the left eye's red, green, blue
        -0.062f, -0.062f, -0.024f,  // green
        -0.048f, -0.050f, -0.017f,  // blue
    };
    constexpr std::array<float, 9> right = {
        -0.011f, -0.032f, -0.007f,  // red out of the right eye's red, green, blue
        0.377f,  0.761f,  0.009f,  // green
        -0.026f, -0.093f, 1.234f,  // blue
    };
    for (std::size_t i = 0; i < 9; ++i) {
        EXPECT_FLOAT_EQ(kDuboisRedCyanLeft[i], left[i]) << "left row " << i / 3 << " column " << i % 3;
        EXPECT_FLOAT_EQ(kDuboisRedCyanRight[i], right[i]) << "right row " << i / 3 << " column " << i % 3;
    }
}

}  // namespace
}  // namespace vergence::stereo
