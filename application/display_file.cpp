#include "application/display_file.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <initializer_list>
#include <numbers>
#include <string_view>

#include <glm/geometric.hpp>
#include <nlohmann/json.hpp>

#include "application/cli_flags.h"
#include "application/options.h"
#include "base/input_file.h"
#include "base/json_nesting.h"

namespace vergence::application {
namespace {

using nlohmann::json;

constexpr double kMaxPlaceM = 1000;  // corners and the head, as --head
constexpr double kMinSideM = 0.001;
constexpr double kMaxToleranceM = 0.1;
// StereoRig::for_screens refuses edges that meet more than asin(0.999) (2.56 degrees) off a
// right angle, whatever the tolerance in metres allows on a small screen.
constexpr double kMaxAngleOffDeg = 2;
constexpr int kMinPixels = 16, kMaxPixels = 8192;  // each side, as --size
constexpr int kMaxWindowPlace = 65536;

std::string number_text(double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.6g", v);
    return buf;
}

std::string point_text(const glm::dvec3& p) {
    return "[" + number_text(p.x) + ", " + number_text(p.y) + ", " + number_text(p.z) + "]";
}

// Errors name the file, the screen and the entry: "--display cave.json: screen "left": size: ...".
struct Reader {
    const std::string& path;

    Error error(const std::string& where, const std::string& what) const {
        return Error{"--display " + path + ": " + (where.empty() ? "" : where + ": ") + what};
    }
    Status known_keys(const json& j, std::initializer_list<std::string_view> keys, const std::string& where) const {
        for (const auto& [key, _] : j.items())
            if (std::find(keys.begin(), keys.end(), key) == keys.end()) {
                std::string list;
                for (std::string_view k : keys) list += (list.empty() ? "" : ", ") + std::string(k);
                return error(where, "unknown key \"" + key + "\" (expected " + list + ")");
            }
        return {};
    }
    Result<double> number(const json& v, const std::string& where, double lo, double hi, const char* unit) const {
        const std::string range = number_text(lo) + " to " + number_text(hi) + (*unit ? " " : "") + unit;
        if (!v.is_number()) return error(where, "expected a number from " + range);
        const double d = v.get<double>();
        if (!(d >= lo && d <= hi)) return error(where, number_text(d) + " is out of range; expected " + range);
        return d;
    }
    Result<int> whole(const json& v, const std::string& where, int lo, int hi, const char* unit) const {
        const std::string range = std::to_string(lo) + " to " + std::to_string(hi) + (*unit ? " " : "") + unit;
        if (!v.is_number_integer()) return error(where, "expected a whole number from " + range);
        // Beyond int64 only as unsigned: too large either way.
        const bool huge = v.is_number_unsigned() && v.get<std::uint64_t>() > static_cast<std::uint64_t>(hi);
        const std::int64_t n = huge ? hi + std::int64_t{1} : v.get<std::int64_t>();
        if (!(n >= lo && n <= hi)) return error(where, v.dump() + " is out of range; expected " + range);
        return static_cast<int>(n);
    }
    // N numbers in an array, each from lo to hi; `shape` says what they are ("[x, y, z] in metres").
    template <std::size_t N>
    Result<std::array<double, N>> numbers(const json& v, const std::string& where, double lo, double hi,
                                          const char* unit, const char* shape) const {
        if (!v.is_array() || v.size() != N) return error(where, std::string("expected ") + shape);
        std::array<double, N> out{};
        for (std::size_t i = 0; i < N; ++i) {
            auto d = number(v[i], where, lo, hi, unit);
            if (!d) return d.error();
            out[i] = *d;
        }
        return out;
    }
    Result<glm::dvec3> point(const json& v, const std::string& where) const {
        auto p = numbers<3>(v, where, -kMaxPlaceM, kMaxPlaceM, "m", "[x, y, z] in metres");
        if (!p) return p.error();
        return glm::dvec3((*p)[0], (*p)[1], (*p)[2]);
    }
};

bool folder_name(const std::string& s) {
    return !s.empty() && s.size() <= 64 && std::all_of(s.begin(), s.end(), [](char c) {
        return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '-' || c == '_';
    });
}

// Kooima's screen: pb - pa and pc - pa must be sides of a rectangle. How far upper_left sits
// along the bottom edge from the perpendicular at lower_left is the error in metres.
Status check_rectangle(const Reader& r, const stereo::Screen& s, double tolerance_m, const std::string& where) {
    const glm::dvec3 bottom = s.lower_right - s.lower_left, left = s.upper_left - s.lower_left;
    const double w = glm::length(bottom), h = glm::length(left);
    if (!(w >= kMinSideM))
        return r.error(where, "degenerate: lower_left to lower_right is " + number_text(w) + " m; a side is at least " +
                                  number_text(kMinSideM) + " m");
    if (!(h >= kMinSideM))
        return r.error(where, "degenerate: lower_left to upper_left is " + number_text(h) + " m; a side is at least " +
                                  number_text(kMinSideM) + " m");
    const double off_m = std::abs(glm::dot(left, bottom / w));
    const double angle_deg = std::acos(std::clamp(glm::dot(bottom / w, left / h), -1.0, 1.0)) * 180 / std::numbers::pi;
    if (off_m > tolerance_m || std::abs(angle_deg - 90) > kMaxAngleOffDeg)
        return r.error(where,
                       "lower_left, lower_right and upper_left are not a rectangle's corners: its edges meet at " +
                           number_text(angle_deg) + " degrees, upper_left " + number_text(off_m) +
                           " m off the perpendicular (rectangle_tolerance_m " + number_text(tolerance_m) + ")");
    return {};
}

Result<DisplayScreen> parse_screen(const Reader& r, const json& j, std::size_t index, double tolerance_m) {
    std::string where = "screens[" + std::to_string(index) + "]";
    if (!j.is_object())
        return r.error(where, "expected an object with name, lower_left, lower_right, upper_left, size");
    DisplayScreen s;
    // The name first, so that every later error names the screen.
    if (!j.contains("name")) return r.error(where, "needs \"name\"");
    if (!j["name"].is_string() || !folder_name(j["name"].get<std::string>()))
        return r.error(where, "name " + j["name"].dump() +
                                  ": expected one word of letters, digits, '-' and '_', at most 64 (it names the "
                                  "screen's output folder)");
    s.name = j["name"].get<std::string>();
    where = "screen \"" + s.name + "\"";
    if (Status k = r.known_keys(j,
                                {"name", "lower_left", "lower_right", "upper_left", "size", "position", "monitor",
                                 "fullscreen", "mode", "node"},
                                where);
        !k)
        return k.error();

    glm::dvec3* corners[] = {&s.corners.lower_left, &s.corners.lower_right, &s.corners.upper_left};
    const char* corner_keys[] = {"lower_left", "lower_right", "upper_left"};
    for (int c = 0; c < 3; ++c) {
        if (!j.contains(corner_keys[c]))
            return r.error(where, std::string("needs \"") + corner_keys[c] +
                                      "\" (lower_left, lower_right, upper_left: its corners [x, y, z] in metres, as "
                                      "the viewer sees them)");
        auto p = r.point(j[corner_keys[c]], where + ": " + corner_keys[c]);
        if (!p) return p.error();
        *corners[c] = *p;
    }
    if (Status rect = check_rectangle(r, s.corners, tolerance_m, where); !rect) return rect.error();

    if (!j.contains("size")) return r.error(where, "needs \"size\" ([width, height] in pixels)");
    const json& size = j["size"];
    if (!size.is_array() || size.size() != 2) return r.error(where + ": size", "expected [width, height] in pixels");
    auto width = r.whole(size[0], where + ": size", kMinPixels, kMaxPixels, "pixels");
    if (!width) return width.error();
    auto height = r.whole(size[1], where + ": size", kMinPixels, kMaxPixels, "pixels");
    if (!height) return height.error();
    s.size = {*width, *height};

    if (j.contains("position") && j.contains("monitor"))
        return r.error(where,
                       "give \"position\" (a window's place) or \"monitor\" (the monitor it opens on), not both");
    if (j.contains("position")) {
        const json& p = j["position"];
        if (!p.is_array() || p.size() != 2) return r.error(where + ": position", "expected [x, y] in pixels");
        std::array<int, 2> xy{};
        for (int i = 0; i < 2; ++i) {
            auto v = r.whole(p[i], where + ": position", -kMaxWindowPlace, kMaxWindowPlace, "pixels");
            if (!v) return v.error();
            xy[i] = *v;
        }
        s.position = xy;
    }
    if (j.contains("monitor")) {
        auto m = r.whole(j["monitor"], where + ": monitor", 0, static_cast<int>(kMaxDisplayScreens) - 1, "");
        if (!m) return m.error();
        s.monitor = *m;
    }
    if (j.contains("fullscreen")) {
        if (!j["fullscreen"].is_boolean()) return r.error(where + ": fullscreen", "expected true or false");
        s.fullscreen = j["fullscreen"].get<bool>();
        if (s.fullscreen && s.position)
            return r.error(where, "\"fullscreen\" fills a monitor: give \"monitor\", not \"position\"");
    }
    if (j.contains("mode")) {
        if (!j["mode"].is_string())
            return r.error(where + ": mode", "expected an output mode: " + stereo::output_mode_list());
        auto m = parse_mode(j["mode"].get<std::string>());
        if (!m) return r.error(where, m.error().message);
        s.mode = *m;
    }
    if (j.contains("node")) {
        auto n = r.whole(j["node"], where + ": node", 0, static_cast<int>(kMaxDisplayScreens) - 1, "");
        if (!n) return n.error();
        s.node = *n;
    }
    return s;
}

Result<TrackerTransform> parse_transform(const Reader& r, const json& j) {
    const std::string where = "tracker_transform";
    if (!j.is_object()) return r.error(where, "expected {\"position\": [x, y, z], \"orientation\": [x, y, z, w]}");
    if (Status k = r.known_keys(j, {"position", "orientation"}, where); !k) return k.error();
    glm::dvec3 t{0.0};
    glm::dquat q{1, 0, 0, 0};
    if (j.contains("position")) {
        auto p = r.numbers<3>(j["position"], where + ": position", -1e6, 1e6, "m", "[x, y, z] in metres");
        if (!p) return p.error();
        t = {(*p)[0], (*p)[1], (*p)[2]};
    }
    if (j.contains("orientation")) {
        auto o = r.numbers<4>(j["orientation"], where + ": orientation", -1, 1, "", "[x, y, z, w], a unit quaternion");
        if (!o) return o.error();
        q = glm::dquat((*o)[3], (*o)[0], (*o)[1], (*o)[2]);
    }
    auto transform = make_tracker_transform(t, q);
    if (!transform) return r.error(where + ": orientation", transform.error().message);
    return transform;
}

Result<DisplayFile> parse_display(const Reader& r, const json& j) {
    if (!j.is_object()) return r.error("", "expected an object with \"screens\"");
    if (Status k = r.known_keys(j, {"screens", "tracker_transform", "ipd_mm", "head", "rectangle_tolerance_m"}, ""); !k)
        return k.error();
    DisplayFile d;
    d.path = r.path;
    if (j.contains("rectangle_tolerance_m")) {
        auto t = r.number(j["rectangle_tolerance_m"], "rectangle_tolerance_m", 0, kMaxToleranceM, "m");
        if (!t) return t.error();
        d.rectangle_tolerance_m = *t;
    }
    if (j.contains("tracker_transform")) {
        auto t = parse_transform(r, j["tracker_transform"]);
        if (!t) return t.error();
        d.tracker_transform = *t;
    }
    if (j.contains("ipd_mm")) {
        auto ipd = r.number(j["ipd_mm"], "ipd_mm", kIpdRange.min, kIpdRange.max, kIpdRange.unit);
        if (!ipd) return ipd.error();
        d.ipd_mm = *ipd;
    }
    if (j.contains("head")) {
        auto h = r.point(j["head"], "head");
        if (!h) return h.error();
        d.head = *h;
    }

    if (!j.contains("screens")) return r.error("", "needs \"screens\", the list of the room's screens");
    const json& screens = j["screens"];
    if (!screens.is_array()) return r.error("screens", "expected a list of screens");
    if (screens.empty()) return r.error("screens", "needs at least one screen");
    if (screens.size() > kMaxDisplayScreens)
        return r.error("screens",
                       std::to_string(screens.size()) + " screens; at most " + std::to_string(kMaxDisplayScreens));
    for (std::size_t i = 0; i < screens.size(); ++i) {
        auto s = parse_screen(r, screens[i], i, d.rectangle_tolerance_m);
        if (!s) return s.error();
        for (std::size_t k = 0; k < d.screens.size(); ++k)
            if (d.screens[k].name == s->name)
                return r.error("screens[" + std::to_string(i) + "]", "the name \"" + s->name + "\" is screens[" +
                                                                         std::to_string(k) +
                                                                         "]'s too; each screen's name is its own");
        d.screens.push_back(std::move(*s));
    }

    // Nodes are the job's ranks: 0..N-1, each driving a screen (a rank with none would idle).
    int last = 0;
    for (const DisplayScreen& s : d.screens) last = std::max(last, s.node);
    for (int n = 0; n <= last; ++n)
        if (std::none_of(d.screens.begin(), d.screens.end(), [n](const DisplayScreen& s) { return s.node == n; }))
            return r.error("", "node " + std::to_string(n) + " drives no screen: nodes are MPI ranks 0 to " +
                                   std::to_string(last) + " and each drives at least one screen");
    d.nodes = last + 1;

    // Kooima's frustum divides by the eye's distance from the screen's plane.
    if (d.head)
        for (const DisplayScreen& s : d.screens)
            if (!(s.corners.distance(*d.head) >= kMinSideM))
                return r.error("screen \"" + s.name + "\"",
                               "the head " + point_text(*d.head) + " is not in front of it (" +
                                   number_text(s.corners.distance(*d.head)) +
                                   " m from its plane; at least 0.001 m): are lower_left, lower_right and "
                                   "upper_left as the viewer sees them?");
    return d;
}

}  // namespace

Result<DisplayFile> load_display_file(const std::string& path) {
    auto text = read_input_file(path, 1 << 20);
    if (!text) return Error{"--display: " + text.error().message};
    if (auto deep = check_json_nesting(*text, path, 16); !deep) return Error{"--display: " + deep.error().message};
    json j;
    try {
        j = json::parse(*text);
    } catch (const json::exception& e) {
        return Error{"--display " + path + ": not JSON: " + one_line(e.what())};
    }
    return parse_display(Reader{path}, j);
}

stereo::StereoRig display_rig(const DisplayFile& display) {
    std::vector<stereo::Screen> screens;
    for (const DisplayScreen& s : display.screens) screens.push_back(s.corners);
    stereo::StereoRig rig = stereo::StereoRig::for_screens(std::move(screens));
    rig.set_ipd(display.ipd_mm / 1000.0);
    return rig;
}

}  // namespace vergence::application
