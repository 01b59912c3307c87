// Text in 3D (the textbook's axis labels): a string rasterized with FreeType from a TrueType
// font (by default DejaVu Sans, Debian's fonts-dejavu-core) into one texture, white with the
// glyphs' coverage as opacity, on a quad in the label's x-y plane facing +z. The quad spans
// the text's ink box (plus a pixel of margin each side), centred on the label's origin; it is
// drawn unlit and alpha-blended in the label's colour. Billboard it to keep it facing you.
#pragma once

#include <memory>
#include <string>

#include <glm/vec3.hpp>

#include "base/result.h"
#include "runtime/scene/node.h"

namespace vergence::runtime {

inline constexpr const char* kDefaultFont = "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf";

struct LabelStyle {
    std::string font = kDefaultFont;
    int pixel_size = 64;  // the font's em in texture pixels
    double em = 0.25;  // the em in the label's units
    glm::vec3 color{1.0f};  // linear RGB
};

struct Label {
    std::shared_ptr<const Mesh> mesh;  // the quad
    Material material;  // unlit, alpha-blended, the text as its texture
    // The ink box in the label's units, centred on its origin: from FreeType's glyph
    // metrics (bitmap offsets and sizes along the pen's advances), not from the pixels.
    double width = 0, height = 0;
};

// An error names the font file or the character FreeType could not render.
Result<Label> make_label(const std::string& text, const LabelStyle& style = {});
// The label as a shape under `parent`.
Shape* add_label(Group& parent, const std::string& name, const Label& label);

}  // namespace vergence::runtime
