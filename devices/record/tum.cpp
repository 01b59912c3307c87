#include "devices/record/tum.h"
#include "base/input_file.h"

#include <charconv>
#include <cmath>
#include <cstdio>

namespace vergence::devices::record {
namespace {

// Shortest text that reads back as the same double.
std::string exact(double v) {
    char buf[40];
    auto [p, ec] = std::to_chars(buf, buf + sizeof buf, v);
    return std::string(buf, p);
}

}  // namespace

std::string format_seconds(Duration t) {
    char buf[40];
    const char* sign = t < 0 ? "-" : "";
    const Duration a = t < 0 ? -t : t;
    std::snprintf(buf, sizeof buf, "%s%lld.%09lld", sign, static_cast<long long>(a / kNanosPerSecond),
                  static_cast<long long>(a % kNanosPerSecond));
    return buf;
}

bool parse_seconds(std::string_view s, Duration& out) {
    // Exact for up to nine decimals; beyond, rounded through a double.
    bool neg = !s.empty() && s[0] == '-';
    std::string_view u = neg ? s.substr(1) : s;
    const auto dot = u.find('.');
    std::int64_t sec = 0, frac = 0;
    const std::string_view whole = u.substr(0, dot);
    if (whole.empty() && dot == std::string_view::npos) return false;
    // Seconds up to 9e9 (285 years): nanoseconds then fit in 63 bits.
    constexpr std::int64_t kMaxSeconds = 9'000'000'000;
    const auto digits = [](std::string_view d) { return d.find_first_not_of("0123456789") == std::string_view::npos; };
    if (!whole.empty()) {
        if (!parse_whole(whole, sec) || sec > kMaxSeconds) return false;
    }
    if (dot != std::string_view::npos) {
        const std::string_view f = u.substr(dot + 1);
        if (!digits(f)) return false;
        if (f.size() > 9) {
            double d = 0;
            if (!parse_number(s, d) || std::abs(d) > static_cast<double>(kMaxSeconds)) return false;
            out = static_cast<Duration>(std::llround(d * 1e9));
            return true;
        }
        if (!f.empty()) {
            if (!parse_whole(f, frac)) return false;
            for (std::size_t k = f.size(); k < 9; ++k) frac *= 10;
        }
    }
    out = sec * kNanosPerSecond + frac;
    if (neg) out = -out;
    return true;
}

namespace {

// A pose's place for messages: "head.tum:213, 2.345000000 s".
std::string pose_at(const TumTrajectory& tr, std::size_t k) {
    const std::string line = k < tr.lines.size() ? ":" + std::to_string(tr.lines[k]) : "";
    return tr.origin + line + ", " + format_seconds(tr.poses[k].time) + " s";
}

}  // namespace

Result<TumTrajectory> parse_tum(std::string_view text, const std::string& origin, bool recorded) {
    TumTrajectory tr;
    tr.origin = origin;
    for (const Line& line : split_lines(text)) {
        if (line.text.empty() || line.text.front() == '#') continue;
        const auto f = split_words(line.text, kSpaceTabComma);
        if (f.empty()) continue;
        auto fail = [&](const std::string& why) -> Result<TumTrajectory> {
            if (line.unterminated) {
                tr.warnings.push_back(where(origin, line.number) + why + std::string(kCutShort));
                return std::move(tr);
            }
            return Error{where(origin, line.number) + why};
        };
        const auto cut = unterminated_last_line(line, origin, recorded, "its last number");
        if (cut && cut->dropped) {
            tr.warnings.push_back(cut->warning);
            return tr;
        }
        if (f.size() != 8) return fail("expected 8 numbers 't tx ty tz qx qy qz qw', got " + std::to_string(f.size()));
        PoseSample s;
        double v[7];
        if (!parse_seconds(f[0], s.time)) return fail("'" + std::string(f[0]) + "' is not a time in seconds");
        for (int k = 0; k < 7; ++k)
            if (!parse_number(f[1 + k], v[k])) return fail("'" + std::string(f[1 + k]) + "' is not a number");
        if (!tr.poses.empty() && s.time < tr.poses.back().time) return fail("time goes backwards");
        const double qn = std::sqrt(v[3] * v[3] + v[4] * v[4] + v[5] * v[5] + v[6] * v[6]);
        if (std::abs(qn - 1) > 1e-3) return fail("the quaternion's length is " + exact(qn) + ", not 1");
        s.pose.position = {v[0], v[1], v[2]};
        s.pose.orientation = glm::dquat(v[6], v[3], v[4], v[5]);  // w, x, y, z
        s.pose.validity = kPositionValid | kOrientationValid;
        s.origin = PoseOrigin::exact;
        tr.poses.push_back(s);
        tr.lines.push_back(line.number);
        // What is left of a cut line may still parse: say so, as the hid-recorder reader does.
        if (cut) tr.warnings.push_back(cut->warning);
    }
    return tr;
}

Status parse_tum_velocities(std::string_view text, const std::string& origin, TumTrajectory& tr, bool cut_short) {
    std::size_t k = 0;  // the pose the next line is for
    int last_line = 0;
    for (const Line& line : split_lines(text)) {
        if (line.text.empty() || line.text.front() == '#') continue;
        const auto f = split_words(line.text, kSpaceTabComma);
        if (f.empty()) continue;
        if (auto cut = unterminated_last_line(line, origin, true, "")) {  // the sidecar is recorded
            tr.warnings.push_back(cut->warning);
            break;
        }
        auto bad = [&](const std::string& why) -> Status { return Error{where(origin, line.number) + why}; };
        if (f.size() != 8) return bad("expected 't vx vy vz wx wy wz validity'");
        Duration t = 0;
        double v[6];
        std::uint32_t validity = 0;
        if (!parse_seconds(f[0], t)) return bad("'" + std::string(f[0]) + "' is not a time in seconds");
        for (int i = 0; i < 6; ++i)
            if (!parse_number(f[1 + i], v[i])) return bad("'" + std::string(f[1 + i]) + "' is not a number");
        if (!parse_whole(f[7], validity) || validity > kPoseAllValid)
            return bad("validity must be 0.." + std::to_string(kPoseAllValid));
        if (k == tr.poses.size())
            return bad("a velocity at " + std::string(f[0]) + " s after the last pose" +
                       (tr.poses.empty() ? " (" + tr.origin + " has none)" : " (" + pose_at(tr, k - 1) + ")") +
                       "; the sidecar holds one line per pose");
        if (tr.poses[k].time != t)
            return bad("time " + std::string(f[0]) + " s is not the time of pose " + std::to_string(k + 1) + " (" +
                       pose_at(tr, k) + "); the sidecar holds one line per pose, at its time");
        Pose& pose = tr.poses[k].pose;
        pose.linear_velocity = {v[0], v[1], v[2]};
        pose.angular_velocity = {v[3], v[4], v[5]};
        pose.validity = validity;
        last_line = line.number;
        ++k;
    }
    if (k + 1 == tr.poses.size() && cut_short) {
        tr.warnings.push_back(where(tr.origin, tr.lines.back()) + "the last pose has no velocity in " + origin +
                              " (the recording was cut short between the two lines; the pose was dropped)");
        tr.poses.pop_back();
        tr.lines.pop_back();
    } else if (k < tr.poses.size()) {
        return Error{origin +
                     (last_line ? ":" + std::to_string(last_line) + ": ends after " + std::to_string(k) + " velocities"
                                : ": holds no velocities") +
                     ", but " + tr.origin + " has " + std::to_string(tr.poses.size()) + " poses (pose " +
                     std::to_string(k + 1) + " at " + pose_at(tr, k) +
                     " has none); the sidecar holds one line per pose: record the session again"};
    }
    tr.has_velocities = true;
    return {};
}

Result<TumTrajectory> read_tum(const std::string& path, const std::optional<std::string>& velocity_path,
                               bool cut_short) {
    auto text = read_input_file(path);
    if (!text) return text.error();
    auto tr = parse_tum(*text, path, velocity_path.has_value());
    if (!tr || !velocity_path) return tr;
    auto vtext = read_input_file(*velocity_path);
    if (!vtext) return vtext.error();
    if (auto s = parse_tum_velocities(*vtext, *velocity_path, *tr, cut_short); !s) return s.error();
    return tr;
}

Result<TumWriter> TumWriter::create(const std::string& path, const std::string& velocity_path) {
    auto p = LineWriter::create(path);
    if (!p) return p.error();
    if (auto s = p->write("# timestamp tx ty tz qx qy qz qw"); !s) return s.error();
    std::optional<LineWriter> v;
    if (!velocity_path.empty()) {
        auto w = LineWriter::create(velocity_path);
        if (!w) return w.error();
        if (auto s = w->write("# timestamp vx vy vz wx wy wz validity (angular velocity in the body frame)"); !s)
            return s.error();
        v = std::move(*w);
    }
    return TumWriter(std::move(*p), std::move(v));
}

Status TumWriter::write(Duration t, const Pose& p) {
    const std::string ts = format_seconds(t);
    const glm::dquat& q = p.orientation;
    const std::string line = ts + " " + exact(p.position.x) + " " + exact(p.position.y) + " " + exact(p.position.z) +
                             " " + exact(q.x) + " " + exact(q.y) + " " + exact(q.z) + " " + exact(q.w);
    if (auto s = poses_.write(line); !s) return s;
    if (!velocities_) return {};
    const std::string vl = ts + " " + exact(p.linear_velocity.x) + " " + exact(p.linear_velocity.y) + " " +
                           exact(p.linear_velocity.z) + " " + exact(p.angular_velocity.x) + " " +
                           exact(p.angular_velocity.y) + " " + exact(p.angular_velocity.z) + " " +
                           std::to_string(p.validity);
    return velocities_->write(vl);
}

}  // namespace vergence::devices::record
