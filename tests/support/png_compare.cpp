// png_compare A.png B.png MAX_CHANNEL_DIFF MAX_FRACTION_DIFFERING
// Exits 0 when the images have the same size, no channel differs by more than
// MAX_CHANNEL_DIFF, and at most MAX_FRACTION_DIFFERING of the pixels differ at all.
#include <cstdio>
#include <cstdlib>

#include "runtime/render/image.h"

int main(int argc, char** argv) {
    if (argc != 5) {
        std::fprintf(stderr, "usage: png_compare A.png B.png MAX_CHANNEL_DIFF MAX_FRACTION\n");
        return 2;
    }
    auto a = vergence::runtime::read_png(argv[1]);
    auto b = vergence::runtime::read_png(argv[2]);
    if (!a || !b) {
        std::fprintf(stderr, "%s\n", (!a ? a.error() : b.error()).message.c_str());
        return 2;
    }
    if (a->width != b->width || a->height != b->height) {
        std::printf("size differs: %dx%d vs %dx%d\n", a->width, a->height, b->width, b->height);
        return 1;
    }
    const int max_diff = std::atoi(argv[3]);
    const double max_fraction = std::atof(argv[4]);
    long differing = 0;
    int worst = 0;
    for (std::size_t i = 0; i < a->rgba.size(); i += 4) {
        int d = 0;
        for (int c = 0; c < 3; ++c) d = std::max(d, std::abs(a->rgba[i + c] - b->rgba[i + c]));
        worst = std::max(worst, d);
        differing += d > 0;
    }
    const double fraction = double(differing) / (a->rgba.size() / 4);
    std::printf("largest channel difference %d, %ld pixels differ (%.4f %%)\n", worst, differing, fraction * 100);
    return worst <= max_diff && fraction <= max_fraction ? 0 : 1;
}
