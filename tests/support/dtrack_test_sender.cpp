// dtrack_test_sender: the DTrack test sender (tests/support/dtrack_sender.h) as a program, for
// CLI tests that run Vergence as a separate process. It sends DTrack2 ASCII frames to
// 127.0.0.1:PORT until SIGTERM or SIGINT or until --duration has passed, and exits 0. A bad
// option prints one line and exits 2.
//
//   dtrack_test_sender --port P [options]
//   --port P                 the receiver's UDP port on 127.0.0.1 (required)
//   --rate HZ                frames per second (default 60)
//   --body KEY=V,...         a standard body (6d). Keys: id (0-based, default 0), pos (metres,
//                            x/y/z), axis (x/y/z, default 0/0/1), deg (angle at t = 0), deg_s
//                            (turn rate, degrees per second), lost (FROM-TO seconds, not tracked;
//                            repeatable within the option: lost=1-2,lost=3-4), quality.
//                            E.g. --body id=0,pos=0.1/-0.2/1.5,axis=0/0/1,deg=90. Repeatable.
//   --flystick KEY=V,...     a Flystick (6df2), ids 0, 1, ... in the order given. Keys: pos,
//                            axis, deg, deg_s, lost as for --body; buttons (count, default 8),
//                            joysticks (count, default 2), press (BUTTON@FROM-TO, repeatable),
//                            joy (values v0/v1/...). E.g. --flystick pos=0/0/1,press=0@1-2,joy=0.5/-0.25
//   --marker KEY=V,...       a single marker (3d). Keys: id (default 1), pos, quality. Repeatable.
//   --with-3d                a 3d line even without markers ("3d 0")
//   --skip-line              also a "6dmt 0" line, which a body receiver skips
//   --list-lost              an untracked body stays in 6d as [id -1.000] and zeros
//   --first-frame N          the first frame counter (default 0)
//   --duration S             stop after S seconds (default: run until a signal)
//   --log FILE               every frame sent (format in dtrack_sender.h)
#include <cstdio>
#include <string>
#include <vector>

#include "tests/support/dtrack_sender.h"
#include "tests/support/peer_cli.h"

using namespace vergence;
using namespace vergence::test;

namespace {

struct Options {
    DtrackSenderConfig sender;
    double duration_s = 0;
    bool has_port = false;
};

Result<DtrackInterval> interval(const std::string& text, const std::string& option) {
    Result<std::vector<double>> v = field_doubles(text, '-', 2, option);
    if (!v) return v.error();
    return DtrackInterval{(*v)[0], (*v)[1]};
}

// The keys --body and --flystick share: the pose (pos, axis, deg, deg_s) and lost intervals.
struct PoseKeys {
    std::array<double, 3> pos{}, axis{0, 0, 1};
    double deg = 0, deg_s = 0;
    std::vector<DtrackInterval> lost;
    // Returns whether `key` was one of them; the error when its value was bad.
    Result<bool> take(const std::string& key, const std::string& value, const std::string& option) {
        if (key == "pos" || key == "axis") {
            Result<std::vector<double>> v = field_doubles(value, '/', 3, option + " " + key);
            if (!v) return v.error();
            (key == "pos" ? pos : axis) = {(*v)[0], (*v)[1], (*v)[2]};
        } else if (key == "deg" || key == "deg_s") {
            Result<double> v = field_double(value, option + " " + key);
            if (!v) return v.error();
            (key == "deg" ? deg : deg_s) = *v;
        } else if (key == "lost") {
            Result<DtrackInterval> i = interval(value, option + " lost");
            if (!i) return i.error();
            lost.push_back(*i);
        } else {
            return false;
        }
        return true;
    }
    DtrackPoseScript script() const { return dtrack_spinning(pos, axis, deg, deg_s); }
};

using KeyValues = std::vector<std::pair<std::string, std::string>>;

Result<KeyValues> key_values(const std::string& text, const std::string& option) {
    KeyValues out;
    for (const std::string& kv : split_fields(text, ',')) {
        const std::size_t eq = kv.find('=');
        if (eq == std::string::npos || eq == 0) return Error{option + ": '" + kv + "' should be KEY=VALUE"};
        out.emplace_back(kv.substr(0, eq), kv.substr(eq + 1));
    }
    return out;
}

Status parse_body(const std::string& text, DtrackSenderConfig& config) {
    Result<KeyValues> kvs = key_values(text, "--body");
    if (!kvs) return kvs.error();
    DtrackBodyConfig b;
    PoseKeys pose;
    for (const auto& [key, value] : *kvs) {
        Result<bool> took = pose.take(key, value, "--body");
        if (!took) return took.error();
        if (*took) continue;
        if (key == "id") {
            Result<int> id = field_int(value, "--body id");
            if (!id) return id.error();
            b.id = *id;
        } else if (key == "quality") {
            Result<double> q = field_double(value, "--body quality");
            if (!q) return q.error();
            b.quality = *q;
        } else {
            return Error{"--body: unknown key '" + key + "' (id, pos, axis, deg, deg_s, lost, quality)"};
        }
    }
    b.pose = pose.script();
    b.lost = pose.lost;
    config.bodies.push_back(b);
    return {};
}

Status parse_flystick(const std::string& text, DtrackSenderConfig& config) {
    Result<KeyValues> kvs = key_values(text, "--flystick");
    if (!kvs) return kvs.error();
    DtrackFlystickConfig f;
    PoseKeys pose;
    std::vector<double> joy;
    for (const auto& [key, value] : *kvs) {
        Result<bool> took = pose.take(key, value, "--flystick");
        if (!took) return took.error();
        if (*took) continue;
        if (key == "buttons" || key == "joysticks") {
            Result<int> n = field_int(value, "--flystick " + key);
            if (!n) return n.error();
            (key == "buttons" ? f.buttons : f.joysticks) = *n;
        } else if (key == "press") {
            const std::size_t at = value.find('@');
            if (at == std::string::npos) return Error{"--flystick press: '" + value + "' should be BUTTON@FROM-TO"};
            Result<int> button = field_int(value.substr(0, at), "--flystick press");
            Result<DtrackInterval> when = interval(value.substr(at + 1), "--flystick press");
            if (!button) return button.error();
            if (!when) return when.error();
            f.presses.push_back({*button, *when});
        } else if (key == "joy") {
            joy.clear();
            for (const std::string& v : split_fields(value, '/')) {
                Result<double> d = field_double(v, "--flystick joy");
                if (!d) return d.error();
                joy.push_back(*d);
            }
        } else {
            return Error{"--flystick: unknown key '" + key +
                         "' (pos, axis, deg, deg_s, lost, buttons, joysticks, press, joy)"};
        }
    }
    f.pose = pose.script();
    f.lost = pose.lost;
    if (!joy.empty()) f.joystick = [joy](double) { return joy; };
    config.flysticks.push_back(f);
    return {};
}

Status parse_marker(const std::string& text, DtrackSenderConfig& config) {
    Result<KeyValues> kvs = key_values(text, "--marker");
    if (!kvs) return kvs.error();
    DtrackMarkerConfig m;
    std::array<double, 3> pos{};
    for (const auto& [key, value] : *kvs) {
        if (key == "id") {
            Result<int> id = field_int(value, "--marker id");
            if (!id) return id.error();
            m.id = *id;
        } else if (key == "pos") {
            Result<std::vector<double>> v = field_doubles(value, '/', 3, "--marker pos");
            if (!v) return v.error();
            pos = {(*v)[0], (*v)[1], (*v)[2]};
        } else if (key == "quality") {
            Result<double> q = field_double(value, "--marker quality");
            if (!q) return q.error();
            m.quality = *q;
        } else {
            return Error{"--marker: unknown key '" + key + "' (id, pos, quality)"};
        }
    }
    m.pos_m = [pos](double) { return pos; };
    config.markers.push_back(m);
    return {};
}

Result<Options> parse(int argc, char** argv) {
    Options o;
    for (int i = 1; i < argc; ++i) {
        const std::string arg = argv[i];
        auto value = [&]() -> std::string { return argv[++i]; };
        Status s;
        if (arg == "--with-3d") {
            o.sender.with_3d = true;
        } else if (arg == "--skip-line") {
            o.sender.skip_line = true;
        } else if (arg == "--list-lost") {
            o.sender.list_lost_bodies = true;
        } else if (i + 1 >= argc) {
            return Error{arg + ": unknown option, or its value is missing (see the header of dtrack_test_sender.cpp)"};
        } else if (arg == "--port") {
            Result<int> p = field_int(value(), arg);
            if (!p) return p.error();
            o.sender.port = *p;
            o.has_port = true;
        } else if (arg == "--rate") {
            Result<double> r = field_double(value(), arg);
            if (!r) return r.error();
            o.sender.rate_hz = *r;
        } else if (arg == "--body") {
            s = parse_body(value(), o.sender);
        } else if (arg == "--flystick") {
            s = parse_flystick(value(), o.sender);
        } else if (arg == "--marker") {
            s = parse_marker(value(), o.sender);
        } else if (arg == "--first-frame") {
            Result<int> n = field_int(value(), arg);
            if (!n) return n.error();
            o.sender.first_frame = static_cast<std::uint32_t>(*n);
        } else if (arg == "--duration") {
            Result<double> d = field_double(value(), arg);
            if (!d) return d.error();
            o.duration_s = *d;
        } else if (arg == "--log") {
            o.sender.log_path = value();
        } else {
            return Error{arg + ": unknown option (see the header of dtrack_test_sender.cpp)"};
        }
        if (!s) return s.error();
    }
    if (!o.has_port) return Error{"--port P is required: the receiver's UDP port on 127.0.0.1"};
    return o;
}

}  // namespace

int main(int argc, char** argv) {
    install_peer_stop_handlers();
    Result<Options> options = parse(argc, argv);
    if (!options) {
        std::fprintf(stderr, "dtrack_test_sender: %s\n", options.error().message.c_str());
        return 2;
    }
    Result<std::unique_ptr<DtrackSender>> sender = DtrackSender::start(options->sender);
    if (!sender) {
        std::fprintf(stderr, "%s\n", sender.error().message.c_str());
        return 2;
    }
    serve_until_stopped(options->duration_s, [](double) {});
    (*sender)->stop();
    return 0;
}
