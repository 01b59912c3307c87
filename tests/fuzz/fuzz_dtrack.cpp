// libFuzzer target for DTrack2's UDP ASCII output (devices/net/dtrack.h): an input is a
// datagram. Whatever is read holds finite numbers, ids and counts in range, controllers in
// -1..1, a time of day, and tracked targets whose quaternion is unit; the lines are read
// independently (the datagram's counts are the sums of its lines' counts); the first 72 bytes
// taken as a matrix give a unit quaternion; a short input read as an address is in range (else
// abort). Seeded with the manual's example lines, flysticks and malformed lines.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <string_view>

#include "devices/net/dtrack.h"

using namespace vergence::devices::net;

namespace {

bool finite(const glm::dvec3& v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); }

void check_unit(const glm::dquat& q) {
    const double n = q.w * q.w + q.x * q.x + q.y * q.y + q.z * q.z;
    if (!std::isfinite(n) || std::abs(n - 1) > 1e-9 || q.w < 0) std::abort();
}

void check_pose(int id, double quality, const glm::dvec3& position_mm, const glm::dmat3& rotation) {
    if (id < 0 || id > 9999 || !std::isfinite(quality) || !finite(position_mm)) std::abort();
    for (int c = 0; c < 3; ++c)
        if (!finite(rotation[c])) std::abort();
    if (quality >= 0) check_unit(rotation_quaternion(rotation));
}

void check(const DtrackFrame& f) {
    if (f.lines < 0 || f.skipped_lines < 0 || f.malformed_lines < 0 || f.markers < 0 ||
        f.skipped_lines + f.malformed_lines > f.lines)
        std::abort();
    if (f.timestamp_s && !(*f.timestamp_s >= 0 && *f.timestamp_s <= 86401)) std::abort();
    if (f.calibrated_bodies && *f.calibrated_bodies < 0) std::abort();
    for (const DtrackBody& b : f.bodies) check_pose(b.id, b.quality, b.position_mm, b.rotation);
    for (const DtrackFlystick& s : f.flysticks) {
        check_pose(s.id, s.quality, s.position_mm, s.rotation);
        if (s.buttons.size() > 256 || s.controllers.size() > 64) std::abort();
        for (const double c : s.controllers)
            if (!(std::abs(c) <= 1.0 + 1e-6)) std::abort();
    }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const std::string_view text(reinterpret_cast<const char*>(data), size);
    const DtrackFrame whole = parse_dtrack(text);
    check(whole);

    // Line by line: a malformed line takes nothing from the others.
    const std::string_view read = text.substr(0, text.find('\0'));
    int lines = 0, skipped = 0, malformed = 0, markers = 0;
    std::size_t bodies = 0, flysticks = 0;
    for (std::size_t pos = 0; pos < read.size();) {
        std::size_t end = read.find_first_of("\r\n", pos);
        if (end == std::string_view::npos) end = read.size();
        const DtrackFrame one = parse_dtrack(read.substr(pos, end - pos));
        lines += one.lines, skipped += one.skipped_lines, malformed += one.malformed_lines, markers += one.markers;
        bodies += one.bodies.size(), flysticks += one.flysticks.size();
        pos = end + 1;
    }
    if (lines != whole.lines || skipped != whole.skipped_lines || malformed != whole.malformed_lines ||
        markers != whole.markers || bodies != whole.bodies.size() || flysticks != whole.flysticks.size())
        std::abort();

    if (size >= 9 * sizeof(double)) {
        glm::dmat3 m;
        for (int c = 0; c < 3; ++c)
            for (int r = 0; r < 3; ++r) std::memcpy(&m[c][r], data + (3 * c + r) * sizeof(double), sizeof(double));
        check_unit(rotation_quaternion(m));
    }

    if (size <= 64) {
        const auto a = parse_dtrack_address(text);
        if (a && (a->bind.empty() || a->bind.size() > 15 || (a->id && *a->id < 0))) std::abort();
        if (!a && a.error().message.find("[ADDR:]PORT[#ID]") == std::string::npos) std::abort();
    }
    return 0;
}
