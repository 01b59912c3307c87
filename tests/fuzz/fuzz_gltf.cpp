// libFuzzer target for the glTF loading path: tinygltf's parse (Debian's shared library,
// not instrumented itself) and everything Vergence reads from it (accessors, indices,
// joints and weights, skins, animations), then a pose of every clip and a CPU skin, which
// touch every index the loader let through. Seeded with tests/data/gltf and small files.
#include <cstddef>
#include <cstdint>

#include "runtime/gltf/gltf_model.h"

using namespace vergence::runtime;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    // No base folder: external buffers and images are not read.
    auto m = GltfModel::load_from_memory({data, size}, "/nonexistent", "fuzz.gltf");
    if (!m) return 0;
    for (int clip = -1; clip < static_cast<int>(m->animations.size()); ++clip) {
        const double end = clip < 0 ? 0.0 : m->animations[static_cast<std::size_t>(clip)].duration_s;
        for (double t : {-1.0, 0.0, end * 0.37, end + 1.0}) {
            (void)m->pose_skinned(clip, t, SkinningMethod::lbs);
            (void)m->pose_skinned(clip, t, SkinningMethod::dqs);
        }
    }
    return 0;
}
