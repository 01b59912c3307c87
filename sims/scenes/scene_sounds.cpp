#include "sims/scenes/scene_sounds.h"

#include <cmath>
#include <cstdint>

namespace vergence::sims {
namespace {

// A small deterministic noise source (a 32-bit LCG, Numerical Recipes' constants).
struct Noise {
    std::uint32_t s = 12345;
    float next() {
        s = s * 1664525u + 1013904223u;
        return static_cast<float>(s >> 8) / 8388608.0f - 1.0f;  // [-1, 1)
    }
};

}  // namespace

std::shared_ptr<const std::vector<float>> rotor_sound() {
    auto v = std::make_shared<std::vector<float>>(kSoundRate * 3 / 2);
    Noise n;
    float lp = 0;
    for (std::size_t i = 0; i < v->size(); ++i) {
        const double t = static_cast<double>(i) / kSoundRate;
        const double pass = 0.5 + 0.5 * std::cos(2 * M_PI * (4.0 / 1.5) * t);  // 4 blade passes per loop
        lp += 0.05f * (n.next() - lp);  // low-passed noise: the rotor wash
        const double whine = 0.25 * std::sin(2 * M_PI * 110 * t) + 0.1 * std::sin(2 * M_PI * 220 * t);
        (*v)[i] = static_cast<float>(0.6 * (whine * (0.6 + 0.4 * pass) + 2.0 * lp * std::pow(pass, 3)));
    }
    return v;
}

std::shared_ptr<const std::vector<float>> crackle_sound() {
    auto v = std::make_shared<std::vector<float>>(kSoundRate, 0.0f);
    Noise n;
    for (int k = 0; k < 60; ++k) {
        const auto start = static_cast<std::size_t>((n.next() * 0.5f + 0.5f) * (kSoundRate - 400));
        const float loud = 0.3f + 0.3f * (n.next() * 0.5f + 0.5f);
        for (std::size_t j = 0; j < 400 && start + j < v->size(); ++j)
            (*v)[start + j] += loud * n.next() * std::exp(-static_cast<float>(j) / 60.0f);
    }
    return v;
}

}  // namespace vergence::sims
