// CPU skinning throughput (docs/PERFORMANCE.md): meshes of 20,000 vertices (the data in
// cache, about 1.4 MB) and 200,000 (14 MB, from memory) with four influences each (random
// joints of 64, random weights summing to 1), positions and normals, skinned by linear blend
// and by dual quaternions on one core; vertices per second, median of 7 runs.
//   skin_bench
#include <cstdio>
#include <random>
#include <vector>

#include <glm/gtc/matrix_transform.hpp>

#include "base/clock.h"
#include "runtime/dynamic/skinning.h"
#include "runtime/frame_stats.h"

using namespace vergence;
using namespace vergence::runtime;

namespace {

void bench(std::size_t kVertices) {
    constexpr std::size_t kJoints = 64;
    std::mt19937 rng(5);
    std::uniform_real_distribution<float> u(-1, 1), w01(0, 1);
    SkinData s;
    s.joints.resize(1);
    s.weights.resize(1);
    for (std::size_t v = 0; v < kVertices; ++v) {
        s.positions.push_back({u(rng), u(rng), u(rng)});
        s.normals.push_back(glm::normalize(glm::vec3(u(rng), u(rng), u(rng)) + glm::vec3(0, 0, 0.01f)));
        glm::vec4 w(w01(rng), w01(rng), w01(rng), w01(rng));
        w /= w.x + w.y + w.z + w.w;
        s.joints[0].push_back({static_cast<std::uint16_t>(rng() % kJoints), static_cast<std::uint16_t>(rng() % kJoints),
                               static_cast<std::uint16_t>(rng() % kJoints),
                               static_cast<std::uint16_t>(rng() % kJoints)});
        s.weights[0].push_back(w);
    }
    std::vector<glm::mat4> joints;
    for (std::size_t j = 0; j < kJoints; ++j)
        joints.push_back(
            glm::translate(glm::mat4(1.0f), glm::vec3(u(rng), u(rng), u(rng))) *
            glm::rotate(glm::mat4(1.0f), u(rng) * 3.0f, glm::normalize(glm::vec3(u(rng), u(rng), u(rng) + 2.0f))));
    SteadyClock clock;
    SkinnedVertices out;
    for (SkinningMethod m : {SkinningMethod::lbs, SkinningMethod::dqs}) {
        std::vector<double> rates;
        skin(s, joints, m, out);  // warm up (allocations)
        for (int run = 0; run < 7; ++run) {
            const Time t0 = clock.now();
            const int kRepeats = static_cast<int>(2'000'000 / kVertices);
            for (int r = 0; r < kRepeats; ++r) skin(s, joints, m, out);
            rates.push_back(static_cast<double>(kVertices) * kRepeats / to_seconds(clock.now() - t0));
        }
        std::printf(
            "%s, %zu vertices: %.1f M vertices/s (4 influences, positions and normals; median of 7 x 2 M)  [%g]\n",
            m == SkinningMethod::lbs ? "LBS" : "DQS", kVertices, runtime::percentiles(rates).median / 1e6,
            static_cast<double>(out.positions[123].x));
    }
}

}  // namespace

int main() {
    bench(20'000);
    bench(200'000);
    return 0;
}
