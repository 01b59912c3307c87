#include "stereo/output_mode.h"

namespace vergence::stereo {
namespace {

struct ModeRow {
    OutputMode mode;
    std::string_view name;
};

constexpr std::array<ModeRow, 13> kModes = {{
    {OutputMode::side_by_side, "side-by-side"},
    {OutputMode::side_by_side_half, "side-by-side-half"},
    {OutputMode::top_bottom, "top-bottom"},
    {OutputMode::top_bottom_half, "top-bottom-half"},
    {OutputMode::anaglyph, "anaglyph"},
    {OutputMode::anaglyph_plain, "anaglyph-plain"},
    {OutputMode::row_interlaced, "row-interlaced"},
    {OutputMode::column_interlaced, "column-interlaced"},
    {OutputMode::checkerboard, "checkerboard"},
    {OutputMode::left, "left"},
    {OutputMode::right, "right"},
    {OutputMode::mono, "mono"},
    {OutputMode::quad_buffer, "quad-buffer"},
}};

constexpr std::array<OutputMode, 13> kModeList = [] {
    std::array<OutputMode, 13> out{};
    for (std::size_t i = 0; i < kModes.size(); ++i) out[i] = kModes[i].mode;
    return out;
}();

}  // namespace

std::string_view mode_name(OutputMode m) {
    for (const auto& row : kModes)
        if (row.mode == m) return row.name;
    return "?";
}

std::optional<OutputMode> parse_output_mode(std::string_view name) {
    for (const auto& row : kModes)
        if (row.name == name) return row.mode;
    return std::nullopt;
}

std::span<const OutputMode> all_output_modes() { return kModeList; }

std::string output_mode_list(bool include_quad_buffer) {
    std::string out;
    for (const auto& row : kModes) {
        if (!include_quad_buffer && row.mode == OutputMode::quad_buffer) continue;
        if (!out.empty()) out += ", ";
        out += row.name;
    }
    return out;
}

OutputMode next_output_mode(OutputMode m) {
    std::size_t i = 0;
    while (kModes[i].mode != m) ++i;
    do {
        i = (i + 1) % kModes.size();
    } while (kModes[i].mode == OutputMode::quad_buffer);
    return kModes[i].mode;
}

EyesNeeded eyes_needed(OutputMode m) {
    switch (m) {
        case OutputMode::left: return {true, false, false};
        case OutputMode::right: return {false, true, false};
        case OutputMode::mono: return {false, false, true};
        default: return {true, true, false};
    }
}

Extent composed_extent(OutputMode m, Extent eye) {
    switch (m) {
        case OutputMode::side_by_side: return {2 * eye.width, eye.height};
        case OutputMode::top_bottom: return {eye.width, 2 * eye.height};
        default: return eye;
    }
}

}  // namespace vergence::stereo
