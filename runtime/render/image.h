// RGBA8 images, top row first, as written to PNG; frame hashes are XXH3-64 of these bytes.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "base/result.h"

namespace vergence::runtime {

struct Image {
    int width = 0, height = 0;
    std::vector<std::uint8_t> rgba;  // width * height * 4 bytes, top row first

    std::uint8_t* pixel(int x, int y) { return &rgba[(static_cast<std::size_t>(y) * width + x) * 4]; }
    const std::uint8_t* pixel(int x, int y) const { return &rgba[(static_cast<std::size_t>(y) * width + x) * 4]; }
};

std::uint64_t image_hash(const Image& img);

// Writes the image as an 8-bit RGBA PNG. The file appears complete or not at all: it is
// written beside the target and renamed into place.
Status write_png(const std::string& path, const Image& img);
Result<Image> read_png(const std::string& path);

}  // namespace vergence::runtime
