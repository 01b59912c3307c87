#include <gtest/gtest.h>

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

TEST(OutputMode, DuboisMatricesAsPublished) {
    // Dubois (2009) red-cyan: the left matrix's first row, the right matrix's last row.
    EXPECT_FLOAT_EQ(kDuboisRedCyanLeft[0], 0.437f);
    EXPECT_FLOAT_EQ(kDuboisRedCyanLeft[2], 0.164f);
    EXPECT_FLOAT_EQ(kDuboisRedCyanRight[8], 1.234f);
    EXPECT_FLOAT_EQ(kDuboisRedCyanRight[4], 0.761f);
}

}  // namespace
}  // namespace vergence::stereo
