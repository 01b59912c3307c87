#include "runtime/effects/text.h"

#include <ft2build.h>
#include FT_FREETYPE_H

#include <algorithm>
#include <climits>
#include <mutex>

namespace vergence::runtime {
namespace {

// One FreeType library for the process (FT_Library is not thread-safe: used under a lock).
std::mutex g_ft_mutex;
FT_Library library() {
    static FT_Library lib = [] {
        FT_Library l = nullptr;
        if (FT_Init_FreeType(&l) != 0) l = nullptr;
        return l;
    }();
    return lib;
}

struct Glyph {
    int left, top, width, rows;  // pixels: left of the pen, above the baseline
    int pen;  // the pen's x
    std::vector<std::uint8_t> coverage;
};

}  // namespace

Result<Label> make_label(const std::string& text, const LabelStyle& style) {
    if (text.empty()) return Error{"label: empty text"};
    if (style.pixel_size <= 0 || style.pixel_size > 512) return Error{"label: pixel size must be 1..512"};
    std::lock_guard lock(g_ft_mutex);
    FT_Library lib = library();
    if (!lib) return Error{"label: FreeType did not initialize"};
    FT_Face face = nullptr;
    if (FT_New_Face(lib, style.font.c_str(), 0, &face) != 0)
        return Error{style.font + ": cannot open the font (install fonts-dejavu-core, or name a TrueType font)"};
    struct Closer {
        FT_Face f;
        ~Closer() { FT_Done_Face(f); }
    } closer{face};
    FT_Set_Pixel_Sizes(face, 0, static_cast<FT_UInt>(style.pixel_size));
    std::vector<Glyph> glyphs;
    int pen = 0;
    int x0 = INT_MAX, x1 = INT_MIN, y0 = INT_MAX, y1 = INT_MIN;  // the ink box, y up
    for (unsigned char ch : text) {
        if (ch >= 0x80) return Error{"label: only ASCII text is supported ('" + text + "')"};
        if (FT_Load_Char(face, ch, FT_LOAD_RENDER) != 0)
            return Error{style.font + ": cannot render the character '" + std::string(1, static_cast<char>(ch)) + "'"};
        const FT_GlyphSlot g = face->glyph;
        Glyph gl{g->bitmap_left,
                 g->bitmap_top,
                 static_cast<int>(g->bitmap.width),
                 static_cast<int>(g->bitmap.rows),
                 pen,
                 {}};
        gl.coverage.resize(static_cast<std::size_t>(gl.width) * gl.rows);
        for (int r = 0; r < gl.rows; ++r)
            std::copy_n(g->bitmap.buffer + r * g->bitmap.pitch, gl.width, gl.coverage.begin() + r * gl.width);
        if (gl.width > 0 && gl.rows > 0) {
            x0 = std::min(x0, pen + gl.left);
            x1 = std::max(x1, pen + gl.left + gl.width);
            y0 = std::min(y0, gl.top - gl.rows);
            y1 = std::max(y1, gl.top);
        }
        glyphs.push_back(std::move(gl));
        pen += static_cast<int>(g->advance.x >> 6);
    }
    if (x0 > x1) return Error{"label: '" + text + "' has no visible glyph"};
    // The texture: the ink box and a pixel of margin; row 0 at the top.
    constexpr int kMargin = 1;
    auto image = std::make_shared<TextureImage>();
    image->width = x1 - x0 + 2 * kMargin;
    image->height = y1 - y0 + 2 * kMargin;
    image->rgba.assign(static_cast<std::size_t>(image->width) * image->height * 4, 0);
    for (std::size_t i = 0; i < image->rgba.size(); i += 4)
        image->rgba[i] = image->rgba[i + 1] = image->rgba[i + 2] = 255;
    for (const Glyph& g : glyphs)
        for (int r = 0; r < g.rows; ++r)
            for (int c = 0; c < g.width; ++c) {
                const int x = g.pen + g.left + c - x0 + kMargin, y = y1 - g.top + r + kMargin;
                std::uint8_t& a = image->rgba[(static_cast<std::size_t>(y) * image->width + x) * 4 + 3];
                a = std::max(a, g.coverage[static_cast<std::size_t>(r) * g.width + c]);
            }
    // The quad: texture pixels at em / pixel_size units each, centred on the ink box.
    const double unit = style.em / style.pixel_size;
    const float hw = static_cast<float>(image->width * unit / 2), hh = static_cast<float>(image->height * unit / 2);
    auto mesh = std::make_shared<Mesh>();
    const glm::vec3 n(0, 0, 1);
    mesh->vertices = {{{-hw, -hh, 0}, n, glm::vec4(1), {0, 1}},
                      {{hw, -hh, 0}, n, glm::vec4(1), {1, 1}},
                      {{hw, hh, 0}, n, glm::vec4(1), {1, 0}},
                      {{-hw, hh, 0}, n, glm::vec4(1), {0, 0}}};
    mesh->indices = {0, 1, 2, 0, 2, 3};
    Label label;
    label.mesh = mesh;
    label.material.unlit = true;
    label.material.two_sided = true;
    label.material.blend = Material::Blend::alpha;
    label.material.diffuse = label.material.ambient = style.color;
    label.material.texture = image;
    label.width = (x1 - x0) * unit;
    label.height = (y1 - y0) * unit;
    return label;
}

Shape* add_label(Group& parent, const std::string& name, const Label& label) {
    auto* s = parent.add(std::make_unique<Shape>(name, label.mesh, label.material));
    s->set_layers(0);
    return s;
}

}  // namespace vergence::runtime
