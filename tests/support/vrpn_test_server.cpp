// vrpn_test_server: the VRPN test peer (tests/support/vrpn_peer.h) as a program, for CLI tests
// that run Vergence as a separate process. It listens on 127.0.0.1 (TCP and UDP, one port),
// writes the port to --port-file once listening, serves until SIGTERM or SIGINT or until
// --duration has passed, and exits 0. A bad option prints one line and exits 2; a port that
// cannot be had exits 1.
//
//   vrpn_test_server [options]
//   --port P                 TCP and UDP port; 0 (the default) picks a free one for both
//   --port-file F            write the port (decimal, a newline) to F, atomically, once listening
//   --tracker NAME:N:RATE[:KEY=V]...
//                            a tracker of N sensors sending Pos_Quat at RATE Hz on the circle
//                            motion of VrpnCircleMotion; keys: radius (m), orbit_hz, spin_hz,
//                            base_z (m), spacing (m), phase_step (rad); a field "velocity"
//                            adds Velocity reports. Repeatable. E.g. Tracker0:2:100:radius=0.3
//   --buttons NAME:COUNT[:EVENTS]
//                            a button device of COUNT buttons; EVENTS is a comma list of
//                            T@BUTTON=STATE (seconds after start), e.g. Button0:4:0.5@0=1,1.5@0=0.
//                            Repeatable.
//   --analog NAME:CHANNELS:RATE[:STEPS]
//                            an analog device sending CHANNELS values at RATE Hz; without STEPS
//                            channel i = i + sin(pi t); STEPS is a comma list of T=V0/V1/...
//                            holding from T on (0 before the first), e.g. Analog0:2:50:0=0.1/0.2,1=0.5/0.6
//   --log FILE               every message sent, one line each (format in vrpn_peer.h)
//   --garbage                malformed messages among the good ones (every --garbage-every
//   --garbage-every N        tracker ticks, default 10)
//   --wrong-cookie           send the cookie of version 08.00 (and accept any client cookie)
//   --restart-at T:PAUSE     at T seconds close every socket, wait PAUSE seconds, listen again
//                            on the same port. Repeatable.
//   --send-timeout S         drop a client whose TCP send has blocked S seconds (default 10)
//   --duration S             stop after S seconds (default: run until a signal)
#include <algorithm>
#include <cstdio>
#include <string>
#include <vector>

#include "base/output_file.h"
#include "tests/support/peer_cli.h"
#include "tests/support/vrpn_peer.h"

using namespace vergence;
using namespace vergence::test;

namespace {

struct Options {
    VrpnPeerConfig peer;
    std::string port_file;
    double duration_s = 0;
    std::vector<std::pair<double, double>> restarts;  // (at, pause)
};

Status parse_tracker(const std::string& value, VrpnPeerConfig& peer) {
    const std::vector<std::string> f = split_fields(value, ':');
    if (f.size() < 3 || f[0].empty()) return Error{"--tracker: expected NAME:SENSORS:RATE, got '" + value + "'"};
    VrpnTrackerConfig t;
    t.name = f[0];
    Result<int> n = field_int(f[1], "--tracker");
    Result<double> rate = field_double(f[2], "--tracker");
    if (!n) return n.error();
    if (!rate) return rate.error();
    t.sensors = *n;
    t.rate_hz = *rate;
    VrpnCircleMotion motion;
    for (std::size_t i = 3; i < f.size(); ++i) {
        if (f[i] == "velocity") {
            t.velocity = true;
            continue;
        }
        const std::size_t eq = f[i].find('=');
        const std::string key = f[i].substr(0, eq);
        Result<double> v = field_double(eq == std::string::npos ? "" : f[i].substr(eq + 1), "--tracker " + key);
        if (!v) return v.error();
        if (key == "radius") motion.radius_m = *v;
        else if (key == "orbit_hz") motion.orbit_hz = *v;
        else if (key == "spin_hz") motion.spin_hz = *v;
        else if (key == "base_z") motion.base_z_m = *v;
        else if (key == "spacing") motion.spacing_m = *v;
        else if (key == "phase_step") motion.phase_step_rad = *v;
        else
            return Error{"--tracker: unknown key '" + key +
                         "' (radius, orbit_hz, spin_hz, base_z, spacing, phase_step, velocity)"};
    }
    t.pose = [motion](int s, double t_s) { return motion.at(s, t_s); };
    peer.trackers.push_back(t);
    return {};
}

Status parse_buttons(const std::string& value, VrpnPeerConfig& peer) {
    const std::vector<std::string> f = split_fields(value, ':');
    if (f.size() < 2 || f.size() > 3 || f[0].empty())
        return Error{"--buttons: expected NAME:COUNT[:T@B=S,...], got '" + value + "'"};
    VrpnButtonConfig b;
    b.name = f[0];
    Result<int> n = field_int(f[1], "--buttons");
    if (!n) return n.error();
    b.buttons = *n;
    for (const std::string& e : split_fields(f.size() == 3 ? f[2] : "", ',')) {
        const std::size_t at = e.find('@'), eq = e.find('=');
        if (at == std::string::npos || eq == std::string::npos || eq < at)
            return Error{"--buttons: event '" + e + "' should be T@BUTTON=STATE"};
        Result<double> t = field_double(e.substr(0, at), "--buttons");
        Result<int> button = field_int(e.substr(at + 1, eq - at - 1), "--buttons");
        Result<int> state = field_int(e.substr(eq + 1), "--buttons");
        if (!t) return t.error();
        if (!button) return button.error();
        if (!state) return state.error();
        b.script.push_back({*t, *button, *state});
    }
    peer.buttons.push_back(b);
    return {};
}

Status parse_analog(const std::string& value, VrpnPeerConfig& peer) {
    const std::vector<std::string> f = split_fields(value, ':');
    if (f.size() < 3 || f.size() > 4 || f[0].empty())
        return Error{"--analog: expected NAME:CHANNELS:RATE[:T=V0/V1,...], got '" + value + "'"};
    VrpnAnalogConfig a;
    a.name = f[0];
    Result<int> n = field_int(f[1], "--analog");
    Result<double> rate = field_double(f[2], "--analog");
    if (!n) return n.error();
    if (!rate) return rate.error();
    a.channels = *n;
    a.rate_hz = *rate;
    std::vector<std::pair<double, std::vector<double>>> steps;
    for (const std::string& s : split_fields(f.size() == 4 ? f[3] : "", ',')) {
        const std::size_t eq = s.find('=');
        if (eq == std::string::npos) return Error{"--analog: step '" + s + "' should be T=V0/V1/..."};
        Result<double> t = field_double(s.substr(0, eq), "--analog");
        Result<std::vector<double>> v =
            field_doubles(s.substr(eq + 1), '/', static_cast<std::size_t>(std::max(0, a.channels)), "--analog");
        if (!t) return t.error();
        if (!v) return v.error();
        steps.emplace_back(*t, *v);
    }
    if (!steps.empty()) {
        std::sort(steps.begin(), steps.end(), [](const auto& x, const auto& y) { return x.first < y.first; });
        const int channels = a.channels;
        a.values = [steps, channels](double t_s) {
            std::vector<double> v(static_cast<std::size_t>(channels), 0.0);
            for (const auto& [from, values] : steps)
                if (t_s >= from) v = values;
            return v;
        };
    }
    peer.analogs.push_back(a);
    return {};
}

Result<Options> parse(int argc, char** argv) {
    Options o;
    for (int i = 1; i < argc; ++i) {
        const std::string arg = argv[i];
        const bool has_value = i + 1 < argc;
        auto value = [&]() -> std::string { return argv[++i]; };
        Status s;
        if (arg == "--garbage") {
            o.peer.garbage = true;
        } else if (arg == "--wrong-cookie") {
            o.peer.wrong_cookie = true;
        } else if (!has_value) {
            return Error{arg + ": unknown option, or its value is missing (see the header of vrpn_test_server.cpp)"};
        } else if (arg == "--port") {
            Result<int> p = field_int(value(), arg);
            if (!p) return p.error();
            o.peer.port = *p;
        } else if (arg == "--port-file") {
            o.port_file = value();
        } else if (arg == "--tracker") {
            s = parse_tracker(value(), o.peer);
        } else if (arg == "--buttons") {
            s = parse_buttons(value(), o.peer);
        } else if (arg == "--analog") {
            s = parse_analog(value(), o.peer);
        } else if (arg == "--log") {
            o.peer.log_path = value();
        } else if (arg == "--garbage-every") {
            Result<int> n = field_int(value(), arg);
            if (!n) return n.error();
            o.peer.garbage_every_ticks = *n;
        } else if (arg == "--restart-at") {
            Result<std::vector<double>> r = field_doubles(value(), ':', 2, arg);
            if (!r) return r.error();
            o.restarts.emplace_back((*r)[0], (*r)[1]);
        } else if (arg == "--send-timeout") {
            Result<double> d = field_double(value(), arg);
            if (!d) return d.error();
            o.peer.send_timeout_s = *d;
        } else if (arg == "--duration") {
            Result<double> d = field_double(value(), arg);
            if (!d) return d.error();
            o.duration_s = *d;
        } else {
            return Error{arg + ": unknown option (see the header of vrpn_test_server.cpp)"};
        }
        if (!s) return s.error();
    }
    std::sort(o.restarts.begin(), o.restarts.end());
    return o;
}

}  // namespace

int main(int argc, char** argv) {
    install_peer_stop_handlers();
    Result<Options> options = parse(argc, argv);
    if (!options) {
        std::fprintf(stderr, "vrpn_test_server: %s\n", options.error().message.c_str());
        return 2;
    }
    Result<std::unique_ptr<VrpnPeer>> peer = VrpnPeer::start(options->peer);
    if (!peer) {
        std::fprintf(stderr, "%s\n", peer.error().message.c_str());
        return 1;
    }
    if (!options->port_file.empty()) {
        const std::string text = std::to_string((*peer)->port()) + "\n";
        Status s =
            write_whole_file(options->port_file, {reinterpret_cast<const std::uint8_t*>(text.data()), text.size()});
        if (!s) {
            std::fprintf(stderr, "vrpn_test_server: %s\n", s.error().message.c_str());
            return 1;
        }
    }
    std::size_t next_restart = 0;
    serve_until_stopped(options->duration_s, [&](double t_s) {
        while (next_restart < options->restarts.size() && options->restarts[next_restart].first <= t_s)
            (*peer)->restart(options->restarts[next_restart++].second);
    });
    (*peer)->stop();
    return 0;
}
