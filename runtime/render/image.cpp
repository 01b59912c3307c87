#include "runtime/render/image.h"

#include <png.h>
#include <xxhash.h>

#include <cstring>

#include "base/output_file.h"

namespace vergence::runtime {

std::uint64_t image_hash(const Image& img) { return XXH3_64bits(img.rgba.data(), img.rgba.size()); }

namespace {

// libpng's output into memory: the file is written in one piece afterwards.
void append_to_vector(png_structp png, png_bytep data, png_size_t length) {
    auto* out = static_cast<std::vector<std::uint8_t>*>(png_get_io_ptr(png));
    out->insert(out->end(), data, data + length);
}
void no_flush(png_structp) {}

}  // namespace

Status write_png(const std::string& path, const Image& img) {
    png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
    png_infop info = png ? png_create_info_struct(png) : nullptr;
    if (!info) {
        png_destroy_write_struct(&png, nullptr);
        return Error{"cannot write " + path + ": out of memory"};
    }
    std::vector<std::uint8_t> bytes;
    if (setjmp(png_jmpbuf(png))) {
        png_destroy_write_struct(&png, &info);
        return Error{"cannot write " + path + ": libpng failed"};
    }
    png_set_write_fn(png, &bytes, append_to_vector, no_flush);
    png_set_IHDR(png, info, img.width, img.height, 8, PNG_COLOR_TYPE_RGBA, PNG_INTERLACE_NONE,
                 PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
    png_set_compression_level(png, 3);  // fast; the images are deterministic at any level
    png_write_info(png, info);
    for (int y = 0; y < img.height; ++y) png_write_row(png, const_cast<png_bytep>(img.pixel(0, y)));
    png_write_end(png, nullptr);
    png_destroy_write_struct(&png, &info);
    return write_whole_file(path, bytes);
}

Result<Image> read_png(const std::string& path) {
    png_image pi;
    std::memset(&pi, 0, sizeof pi);
    pi.version = PNG_IMAGE_VERSION;
    if (!png_image_begin_read_from_file(&pi, path.c_str())) return Error{"cannot read " + path + ": " + pi.message};
    pi.format = PNG_FORMAT_RGBA;
    Image img;
    img.width = static_cast<int>(pi.width);
    img.height = static_cast<int>(pi.height);
    img.rgba.resize(PNG_IMAGE_SIZE(pi));
    if (!png_image_finish_read(&pi, nullptr, img.rgba.data(), 0, nullptr)) {
        png_image_free(&pi);
        return Error{"cannot read " + path + ": " + pi.message};
    }
    return img;
}

}  // namespace vergence::runtime
