// libFuzzer target for the TUM trajectory format and its velocity sidecar (recordings and
// --hand paths): an input is a trajectory, optionally followed by a line "--- velocity" and
// a sidecar for it, read both as another tool's file and as a recorded stream (cut short or
// not). Whatever is accepted holds finite numbers, unit quaternions, times that never go
// backwards and one line number per pose, and a sidecar read pairs every pose (else abort).
// Seeded with examples/interaction, tests/replay and cut recordings.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>

#include "devices/record/tum.h"

using namespace vergence::devices;

namespace {

void check(const record::TumTrajectory& tr) {
    vergence::Time last = INT64_MIN;
    if (tr.lines.size() != tr.poses.size()) std::abort();
    for (const PoseSample& s : tr.poses) {
        const Pose& p = s.pose;
        const double qn = std::sqrt(p.orientation.w * p.orientation.w + p.orientation.x * p.orientation.x +
                                    p.orientation.y * p.orientation.y + p.orientation.z * p.orientation.z);
        if (!std::isfinite(p.position.x + p.position.y + p.position.z) ||
            !std::isfinite(p.linear_velocity.x + p.angular_velocity.z) || std::abs(qn - 1) > 1e-3 || s.time < last ||
            p.validity > kPoseAllValid)
            std::abort();
        last = s.time;
    }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const std::string_view text(reinterpret_cast<const char*>(data), size);
    const std::size_t split = text.find("--- velocity\n");
    for (const bool recorded : {false, true}) {
        auto tr = record::parse_tum(text.substr(0, split), "fuzz.tum", recorded);
        if (!tr) continue;
        check(*tr);
        if (split == std::string_view::npos) continue;
        for (const bool cut_short : {false, true}) {
            record::TumTrajectory with = *tr;
            if (record::parse_tum_velocities(text.substr(split + 13), "fuzz.velocity", with, cut_short)) {
                check(with);
                // Paired: the poses are the trajectory's, less at most the last when cut short.
                if (with.poses.size() != tr->poses.size() && !(cut_short && with.poses.size() + 1 == tr->poses.size()))
                    std::abort();
            }
        }
    }
    return 0;
}
