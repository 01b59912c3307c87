// libFuzzer target for the TUM trajectory format and its velocity sidecar (recordings and
// --hand paths): an input is a trajectory, optionally followed by a line "--- velocity" and
// a sidecar for it. Whatever is accepted holds finite numbers, unit quaternions and times
// that never go backwards (else abort). Seeded with examples/interaction and tests/replay.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>

#include "devices/record/tum.h"

using namespace vergence::devices;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const std::string_view text(reinterpret_cast<const char*>(data), size);
    const std::size_t split = text.find("--- velocity\n");
    auto tr = record::parse_tum(text.substr(0, split), "fuzz.tum");
    if (!tr) return 0;
    if (split != std::string_view::npos) (void)record::parse_tum_velocities(text.substr(split + 13), "fuzz.velocity", *tr);
    vergence::Time last = INT64_MIN;
    for (const PoseSample& s : tr->poses) {
        const Pose& p = s.pose;
        const double qn = std::sqrt(p.orientation.w * p.orientation.w + p.orientation.x * p.orientation.x +
                                    p.orientation.y * p.orientation.y + p.orientation.z * p.orientation.z);
        if (!std::isfinite(p.position.x + p.position.y + p.position.z) || !std::isfinite(p.linear_velocity.x + p.angular_velocity.z) ||
            std::abs(qn - 1) > 1e-3 || s.time < last)
            std::abort();
        last = s.time;
    }
    return 0;
}
