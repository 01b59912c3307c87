#include "runtime/render/image.h"

#include <png.h>
#include <xxhash.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <memory>

namespace vergence::runtime {
namespace {

struct FileCloser {
    void operator()(std::FILE* f) const { std::fclose(f); }
};
using File = std::unique_ptr<std::FILE, FileCloser>;

}  // namespace

std::uint64_t image_hash(const Image& img) { return XXH3_64bits(img.rgba.data(), img.rgba.size()); }

Status write_png(const std::string& path, const Image& img) {
    const std::string tmp = path + ".part";
    std::FILE* raw = std::fopen(tmp.c_str(), "wb");
    if (!raw) return Error{"cannot write " + tmp + ": " + std::strerror(errno)};
    File f(raw);
    png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
    png_infop info = png ? png_create_info_struct(png) : nullptr;
    if (!info) {
        png_destroy_write_struct(&png, nullptr);
        std::remove(tmp.c_str());
        return Error{"cannot write " + path + ": out of memory"};
    }
    if (setjmp(png_jmpbuf(png))) {
        png_destroy_write_struct(&png, &info);
        f.reset();
        std::remove(tmp.c_str());
        return Error{"cannot write " + path + ": libpng failed (disk full?)"};
    }
    png_init_io(png, f.get());
    png_set_IHDR(png, info, img.width, img.height, 8, PNG_COLOR_TYPE_RGBA, PNG_INTERLACE_NONE,
                 PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
    png_set_compression_level(png, 3);  // fast; the images are deterministic at any level
    png_write_info(png, info);
    for (int y = 0; y < img.height; ++y)
        png_write_row(png, const_cast<png_bytep>(img.pixel(0, y)));
    png_write_end(png, nullptr);
    png_destroy_write_struct(&png, &info);
    if (std::fflush(f.get()) != 0 || std::ferror(f.get())) {
        f.reset();
        std::remove(tmp.c_str());
        return Error{"cannot write " + path + ": " + std::strerror(errno)};
    }
    f.reset();
    if (std::rename(tmp.c_str(), path.c_str()) != 0) {
        std::remove(tmp.c_str());
        return Error{"cannot write " + path + ": " + std::strerror(errno)};
    }
    return {};
}

Result<Image> read_png(const std::string& path) {
    png_image pi;
    std::memset(&pi, 0, sizeof pi);
    pi.version = PNG_IMAGE_VERSION;
    if (!png_image_begin_read_from_file(&pi, path.c_str()))
        return Error{"cannot read " + path + ": " + pi.message};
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
