#include "application/run_devices.h"

#include <algorithm>
#include <filesystem>

#include <nlohmann/json.hpp>

#include "application/net_devices.h"
#include "application/options.h"
#include "base/input_file.h"
#include "base/json_nesting.h"
#include "devices/can/socketcan.h"
#include "devices/device_identity.h"
#include "devices/hid/dk2_driver.h"
#include "devices/hid/hid_drivers.h"
#include "devices/hid/hidraw_node.h"
#include "devices/hid/hidraw_source.h"
#include "devices/pose_driver.h"
#include "devices/record/candump.h"
#include "devices/record/tum.h"
#include "devices/usb/libusb_source.h"
#include "devices/usb/xbox360_driver.h"
#include "sims/devices/simulated_controller.h"
#include "sims/devices/tracker_stream.h"

namespace vergence::application {
namespace {

Result<sims::SimulatedTracker> simulated_tracker(const std::string& spec, const ViewerRest& rest) {
    using sims::SimulatedTracker;
    if (spec == "sim:still") return SimulatedTracker::still(rest.head);
    if (spec == "sim:orbit") {
        // The head circles 15 cm around its place in front of the screen, parallel to it, once
        // every 12 s, always looking at the screen's centre: motion parallax through the
        // screen as a window.
        sims::OrbitMotion m;
        m.centre = rest.head;
        m.axis = rest.axis;
        m.radius_m = 0.15;
        m.period_s = 12.0;
        m.look_at = rest.look_at;
        return SimulatedTracker::orbit(m);
    }
    if (spec == "sim:wobble") {
        sims::WobbleMotion m;
        m.base = rest.head;
        return SimulatedTracker::wobble(m);
    }
    return Error{"unknown tracker '" + spec +
                 "'; choose one of: sim:still, sim:orbit, sim:wobble, replay:DIR, hid, hid:/dev/hidrawN, "
                 "vrpn:NAME@HOST[:PORT][#SENSOR], vrpn:NAME@tcp://HOST:PORT[#SENSOR], dtrack:[ADDR:]PORT[#BODY]"};
}

// "hid" (any device) or "hid:/dev/hidrawN" (that node): the node, or "" for any.
std::optional<std::string> hid_spec(const std::string& s) {
    if (s == "hid") return std::string();
    if (s.rfind("hid:", 0) == 0) return s.substr(4);
    return std::nullopt;
}

// The proxies the application reads by role. A headset's right controller is the hand that
// points and the controller that binds.
void add_role_proxies(RunDevices& dd, bool xr) {
    dd.head = &dd.hub->proxy({"", "", "head"});
    dd.controller = &dd.hub->proxy({"", "", xr ? "right-controller" : "controller"});
    dd.hand = &dd.hub->proxy({"", "", xr ? "right" : "hand"});
}

}  // namespace

Status check_session_folder(const std::string& spec, const std::string& dir) {
    std::error_code ec;
    const auto st = std::filesystem::status(dir, ec);
    if (std::filesystem::is_directory(st)) return {};
    return Error{spec + ": not a recorded session: " +
                 (std::filesystem::exists(st) ? "it is a file; give the folder `vergence record --out` wrote"
                                              : "no such folder")};
}

bool uses_real_devices(const RunOptions& o) {
    return o.replay_dir.empty() && (hid_spec(o.tracker) || hid_spec(o.controller) || o.controller == "usb" ||
                                    (!o.can_device.empty() && o.can_log.empty()) || net_spec(o.tracker) ||
                                    net_spec(o.hand) || net_spec(o.controller));
}

Result<RunDevices> make_run_devices(const RunOptions& o, Clock& clock, bool virtual_clock, Time epoch,
                                    const ViewerRest& rest) {
    RunDevices dd;
    // A headset's devices are fed by the frame loop itself (XrInputs), so they are read there
    // too, unless real devices need reader threads.
    const bool xr_live = o.xr && o.replay_dir.empty();
    dd.hub = std::make_unique<devices::DeviceHub>(clock, virtual_clock || (xr_live && !uses_real_devices(o))
                                                             ? devices::DeviceHub::Mode::pumped
                                                             : devices::DeviceHub::Mode::threaded);
    dd.hub->add_driver(std::make_unique<devices::PoseStreamDriver>());
    for (auto& drv : devices::hid::hid_drivers()) dd.hub->add_driver(std::move(drv));
    dd.hub->add_driver(std::make_unique<devices::usb::Xbox360Driver>());

    // A recorded session: every device of it (replay), or only its head (--tracker replay:DIR).
    const bool tracker_replay = o.tracker.rfind("replay:", 0) == 0;
    const auto hid_tracker = o.replay_dir.empty() ? hid_spec(o.tracker) : std::nullopt;
    const auto hid_controller = o.replay_dir.empty() ? hid_spec(o.controller) : std::nullopt;
    if (hid_tracker || hid_controller) {
        // One source for both: a device is the head when --tracker names it (or, with plain
        // hid, when it is a head tracker), otherwise the controller.
        devices::hid::HidrawSourceOptions ho;
        devices::DeviceHub* hub = dd.hub.get();
        const std::string tracker_path = hid_tracker.value_or(""), controller_path = hid_controller.value_or("");
        const bool any_tracker = hid_tracker && tracker_path.empty(),
                   any_controller = hid_controller && controller_path.empty();
        ho.wanted = [=](const devices::DeviceDescriptor& d) {
            if (!hub->has_driver(d)) return false;
            if (d.role == "head") return hid_tracker && (any_tracker || d.path == tracker_path);
            return hid_controller && (any_controller || d.path == controller_path);
        };
        ho.role_of = [=](const devices::DeviceDescriptor& d) {
            if (hid_tracker && !tracker_path.empty())
                return std::string(d.path == tracker_path ? "head" : "controller");
            return devices::default_role(d);
        };
        // A node named is needed now (the reason it cannot be opened, the udev rule for
        // permissions); a device picked by kind may come later, by hotplug.
        for (const auto& [flag, path] :
             {std::pair{"--tracker ", tracker_path}, std::pair{"--controller ", controller_path}})
            if (!path.empty())
                if (auto s = devices::hid::check_hidraw_node(path); !s) return Error{flag + s.error().message};
        bool tracker_seen = false, controller_seen = false;
        for (const auto& e : devices::hid::enumerate_hidraw()) {
            devices::DeviceDescriptor d = e.descriptor;
            d.role = ho.role_of(d);
            if (!ho.wanted(d)) continue;
            (d.role == "head" ? tracker_seen : controller_seen) = true;
        }
        if (any_tracker && !tracker_seen)
            std::fprintf(stderr,
                         "%s: waiting for a HID head tracker (--tracker hid): none is plugged in yet; "
                         "it is taken when it comes\n",
                         program_name());
        if (any_controller && !controller_seen)
            std::fprintf(stderr,
                         "%s: waiting for a HID game controller (--controller hid): none is plugged in "
                         "yet; it is taken when it comes\n",
                         program_name());
        auto src = devices::hid::HidrawSource::create(clock, std::move(ho));
        if (!src) return src.error();
        dd.hub->add_source(std::move(*src));
    }
    const std::string session_dir = !o.replay_dir.empty() ? o.replay_dir : (tracker_replay ? o.tracker.substr(7) : "");
    if (tracker_replay && o.replay_dir.empty())
        if (auto s = check_session_folder("--tracker " + o.tracker, session_dir); !s) return s.error();
    if (!session_dir.empty()) {
        auto src = devices::replay::ReplaySource::open(session_dir, clock, epoch);
        if (!src) return src.error();
        if (o.replay_dir.empty()) (*src)->only_role("head");
        dd.replay = src->get();
        dd.hub->add_source(std::move(*src));
    }
    // Network trackers (VRPN, DTrack): one source of theirs, the clients started now.
    if (o.replay_dir.empty()) {
        NetDeviceSpecs net;
        net.tracker = o.tracker;
        net.hand = o.hand;
        net.controller = o.controller;
        if (!o.tracker_transform.empty()) {
            auto t = parse_tracker_transform(o.tracker_transform);
            if (!t) return t.error();
            net.transform = *t;
        }
        if (!o.controller_map.empty()) {
            auto m = load_controller_map(o.controller_map);
            if (!m) return m.error();
            net.controller_map = std::move(*m);
        }
        auto source = make_net_source(net, clock);
        if (!source) return source.error();
        dd.net = source->get();
        if (*source) dd.hub->add_source(std::move(*source));
    }
    auto sim = std::make_unique<sims::SimulatedSource>();
    dd.sims = sim.get();
    if (xr_live) dd.xr_inputs = std::make_unique<XrInputs>(*sim);
    if (o.replay_dir.empty() && !tracker_replay && !hid_tracker && !o.xr && !net_spec(o.tracker)) {
        auto tracker = simulated_tracker(o.tracker, rest);
        if (!tracker) return tracker.error();
        devices::DeviceDescriptor d;
        d.path = "sim:" + o.tracker.substr(4);
        d.name = "Vergence simulated head tracker (" + o.tracker + ")";
        d.role = "head";
        d.transport = devices::TransportKind::pose;
        sim->add(d, [t = *tracker, &clock, epoch]() -> Result<devices::Transport> {
            sims::SimulatedTracker copy = t;
            copy.set_epoch(epoch);
            devices::Transport tr;
            tr.pose = std::make_unique<sims::TrackerStream>("head", copy, kTrackerRateHz, clock, epoch);
            return tr;
        });
    }
    if (!o.hand.empty() && o.replay_dir.empty() && !net_spec(o.hand)) {
        // A tracked hand controller (its pose from the tracking system, its buttons on the
        // controller): a TUM trajectory in tracking metres, times from the run's start,
        // played as keyframes.
        if (o.hand.rfind("sim:", 0) != 0)
            return Error{"--hand " + o.hand +
                         ": expected sim:FILE (a TUM trajectory: t tx ty tz qx qy qz qw per line), "
                         "vrpn:NAME@HOST[:PORT][#SENSOR] or dtrack:[ADDR:]PORT#BODY"};
        auto tum = devices::record::read_tum(o.hand.substr(4), std::nullopt);
        if (!tum) return tum.error();
        for (const std::string& w : tum->warnings) std::fprintf(stderr, "%s: warning: %s\n", program_name(), w.c_str());
        std::vector<sims::Keyframe> keys;
        for (const auto& p : tum->poses) keys.push_back({epoch + p.time, p.pose.position, p.pose.orientation});
        auto path = sims::SimulatedTracker::path(std::move(keys));
        if (!path) return Error{"--hand " + o.hand + ": " + path.error().message};
        devices::DeviceDescriptor d;
        d.path = o.hand;
        d.name = "Vergence simulated hand controller (" + o.hand + ")";
        d.role = "hand";
        d.transport = devices::TransportKind::pose;
        sim->add(d, [t = *path, &clock, epoch]() -> Result<devices::Transport> {
            devices::Transport tr;
            tr.pose = std::make_unique<sims::TrackerStream>("hand", t, kTrackerRateHz, clock, epoch);
            return tr;
        });
    }
    if (o.controller == "usb" && o.replay_dir.empty()) {
        // Any USB controller a driver claims (the wired Xbox 360 protocol), through libusb.
        devices::usb::LibusbSourceOptions uo;
        devices::DeviceHub* hub = dd.hub.get();
        uo.wanted = [hub](const devices::DeviceDescriptor& d) { return hub->has_driver(d); };
        const auto present = devices::usb::enumerate_usb();
        if (std::none_of(present.begin(), present.end(), uo.wanted))
            std::fprintf(stderr,
                         "%s: waiting for a USB pad (--controller usb: the wired Xbox 360 protocol): none "
                         "is plugged in yet; it is taken when it comes\n",
                         program_name());
        auto src = devices::usb::LibusbSource::create(clock, std::move(uo));
        if (!src) return src.error();
        dd.hub->add_source(std::move(*src));
    }
    if (!o.controller.empty() && o.replay_dir.empty() && !hid_controller && o.controller != "usb" &&
        !net_spec(o.controller)) {
        if (o.controller.rfind("sim:", 0) != 0)
            return Error{"--controller " + o.controller +
                         ": expected sim:SCRIPT (a controller script file), hid, hid:/dev/hidrawN, usb, "
                         "vrpn:NAME@HOST[:PORT] or dtrack:[ADDR:]PORT#FLYSTICK"};
        auto script = sims::load_controller_script(o.controller.substr(4));
        if (!script) return script.error();
        sims::SimulatedHidConfig cfg = sims::controller_config(std::move(*script));
        auto probe = sims::SimulatedHidTransport::create(cfg, clock, epoch);
        if (!probe) return probe.error();
        devices::DeviceDescriptor d = devices::hid_descriptor(cfg.info);
        d.role = "controller";
        d.usage_page = 0x01;
        d.usage = 0x05;
        sim->add(d, [cfg, &clock, epoch]() -> Result<devices::Transport> {
            auto t = sims::SimulatedHidTransport::create(cfg, clock, epoch);
            if (!t) return t.error();
            devices::Transport tr;
            tr.hid = std::move(*t);
            return tr;
        });
    }
    if (!o.can_device.empty()) {
        // A CAN device: its driver knows the description; the bus is the live interface, a
        // candump log played on it (--can-log), or the session's recording (replay).
        auto config = devices::can::load_can_device(o.can_device);
        if (!config) return config.error();
        for (const std::string& w : config->dbc.warnings) std::fprintf(stderr, "%s: %s\n", program_name(), w.c_str());
        const devices::DeviceDescriptor d = config->descriptor();
        dd.can_outputs = config->outputs;
        dd.can_role = config->role;
        dd.hub->add_driver(std::make_unique<devices::can::CanDriver>(*config, clock));
        if (!o.replay_dir.empty()) {
            // The session's CAN stream, through the replay source.
        } else if (!o.can_log.empty()) {
            auto log = devices::record::read_candump(o.can_log);
            if (!log) return log.error();
            for (const std::string& w : log->warnings) std::fprintf(stderr, "%s: %s\n", program_name(), w.c_str());
            devices::DeviceDescriptor ld = d;
            ld.path = "log:" + o.can_log;
            sim->add(ld, [log = std::move(*log), iface = d.path, &clock, epoch]() -> Result<devices::Transport> {
                devices::Transport tr;
                tr.can = devices::replay::make_replay_can(iface, log, clock, epoch);
                return tr;
            });
        } else {
            // Say now why the device may not come (no CAN in the kernel, no such interface,
            // down); the source binds it whenever the interface is there and up.
            if (auto probe = devices::can::SocketCanTransport::open(d.path, clock); !probe)
                std::fprintf(stderr, "%s: warning: %s; the demo runs and waits for it\n", program_name(),
                             probe.error().message.c_str());
            dd.hub->add_source(std::make_unique<devices::can::SocketCanSource>(std::vector{d}, clock));
        }
    }
    dd.hub->add_source(std::move(sim));
    add_role_proxies(dd, o.xr);
    return dd;
}

Result<RunDevices> make_mirror_devices(Clock& clock) {
    RunDevices dd;
    dd.hub = std::make_unique<devices::DeviceHub>(clock, devices::DeviceHub::Mode::pumped);
    dd.mirror = &devices::mirror::add_mirror(*dd.hub);
    add_role_proxies(dd, false);
    return dd;
}

Result<std::vector<SessionFolder::File>> session_can_files(const std::string& description) {
    namespace fs = std::filesystem;
    auto config = devices::can::load_can_device(description);
    if (!config) return config.error();
    // Read again to keep the user's own keys; the file may have changed since the load.
    auto text = read_input_file(description);
    if (!text) return text.error();
    if (auto deep = check_json_nesting(*text, description); !deep) return deep.error();
    nlohmann::json j = nlohmann::json::parse(*text, nullptr, /*allow_exceptions=*/false);
    if (j.is_discarded() || !j.is_object()) return Error{description + ": changed while being read; try again"};
    auto dbc = read_input_file(config->dbc_path);
    if (!dbc) return Error{"cannot copy the DBC into the session: " + dbc.error().message};
    const std::string dbc_name = fs::path(config->dbc_path).filename().string();
    j["dbc"] = dbc_name;
    return std::vector<SessionFolder::File>{{dbc_name, std::move(*dbc)}, {kSessionCanDevice, j.dump(2) + "\n"}};
}

}  // namespace vergence::application
