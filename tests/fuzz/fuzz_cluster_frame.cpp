// libFuzzer target for a cluster's frame message (application/cluster_frame.h): the bytes a
// worker receives each frame. A decode either fails with a "cluster frame: " error, or gives a
// frame whose encoding decodes again to the same bytes (else abort). Seeded with encodings of
// a few frames (tests/fuzz/seeds_cluster_frame, written by ClusterFrame.TheFuzzSeedsAreTheseFrames).
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <span>
#include <vector>

#include "application/cluster_frame.h"

using namespace vergence::application;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const auto f = decode_cluster_frame(std::span(data, size));
    if (!f) {
        if (f.error().message.rfind("cluster frame: ", 0) != 0) std::abort();
        return 0;
    }
    if (f.value().steps.size() != static_cast<std::size_t>(f.value().timing.fixed_steps)) std::abort();
    const std::vector<std::uint8_t> once = encode_cluster_frame(f.value());
    const auto again = decode_cluster_frame(once);
    if (!again) std::abort();
    if (encode_cluster_frame(again.value()) != once) std::abort();
    return 0;
}
