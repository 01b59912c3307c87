// Stereo output modes: how the left and right eye images are composed into one frame.
// The composition itself runs on the GPU (runtime/render/compositor); this file holds what
// a mode means: its name, which eyes it needs, the frame it produces, its colour matrices.
#pragma once

#include <array>
#include <optional>
#include <span>
#include <string>
#include <string_view>

namespace vergence::stereo {

enum class OutputMode {
    side_by_side,  // left | right, each at full eye size (frame 2W x H)
    side_by_side_half,  // left | right, each squeezed to half width (frame W x H)
    top_bottom,  // left above right, full size (frame W x 2H)
    top_bottom_half,  // left above right, each squeezed to half height (frame W x H)
    anaglyph,  // red-cyan, Dubois least-squares matrices, in linear RGB
    anaglyph_plain,  // red from the left eye, green and blue from the right
    row_interlaced,  // even rows (from the top) left, odd rows right
    column_interlaced,  // even columns (from the left) left, odd columns right
    checkerboard,  // (x + y) even left, odd right
    left,  // the left eye only
    right,  // the right eye only
    mono,  // the centre eye only: no stereo
    quad_buffer,  // GL_BACK_LEFT / GL_BACK_RIGHT where the GL configuration has stereo
};

struct Extent {
    int width = 0, height = 0;
    bool operator==(const Extent&) const = default;
};

std::string_view mode_name(OutputMode m);
std::optional<OutputMode> parse_output_mode(std::string_view name);
std::span<const OutputMode> all_output_modes();
// "side-by-side, side-by-side-half, ..." for messages; optionally without quad-buffer.
std::string output_mode_list(bool include_quad_buffer = true);
// The next mode when cycling at run time (quad-buffer is skipped: it needs its own context).
OutputMode next_output_mode(OutputMode m);

struct EyesNeeded {
    bool left = false, right = false, centre = false;
};
EyesNeeded eyes_needed(OutputMode m);

// The composed frame for eye images of size `eye`.
Extent composed_extent(OutputMode m, Extent eye);

// Dubois, "Conversion of a stereo pair to anaglyph with the least-squares projection
// method" (2009), red-cyan: out = L * left + R * right on linear RGB, row-major 3x3.
inline constexpr std::array<float, 9> kDuboisRedCyanLeft = {0.437f,  0.449f,  0.164f,  -0.062f, -0.062f,
                                                            -0.024f, -0.048f, -0.050f, -0.017f};
inline constexpr std::array<float, 9> kDuboisRedCyanRight = {-0.011f, -0.032f, -0.007f, 0.377f, 0.761f,
                                                             0.009f,  -0.026f, -0.093f, 1.234f};
// Plain red-cyan as the same pair of matrices.
inline constexpr std::array<float, 9> kPlainRedCyanLeft = {1, 0, 0, 0, 0, 0, 0, 0, 0};
inline constexpr std::array<float, 9> kPlainRedCyanRight = {0, 0, 0, 0, 1, 0, 0, 0, 1};

}  // namespace vergence::stereo
