#include "application/net_devices.h"

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <mutex>
#include <variant>

#include <nlohmann/json.hpp>

#include "application/cli_flags.h"
#include "application/options.h"
#include "application/push_feeds.h"
#include "base/input_file.h"
#include "base/json_nesting.h"
#include "base/text_lines.h"
#include "devices/device_identity.h"
#include "devices/gamepad.h"
#include "devices/net/dtrack.h"
#include "devices/net/vrpn_client.h"

namespace vergence::application {
namespace {

constexpr int kPadButtons = 32, kPadAxes = 8;
constexpr const char* kAxisNames[kPadAxes] = {"x", "y", "z", "rx", "ry", "rz", "slider", "dial"};

bool starts(const std::string& s, const char* prefix) { return s.rfind(prefix, 0) == 0; }

}  // namespace

bool net_spec(const std::string& spec) { return starts(spec, "vrpn:") || starts(spec, "dtrack:"); }

Result<TrackerTransform> parse_tracker_transform(const std::string& text) {
    constexpr NumberRange kMetres{-1e6, 1e6, "m"}, kUnit{-1, 1, ""};
    auto v = parse_numbers<7>("--tracker-transform", text,
                              {{{"TX", kMetres},
                                {"TY", kMetres},
                                {"TZ", kMetres},
                                {"QX", kUnit},
                                {"QY", kUnit},
                                {"QZ", kUnit},
                                {"QW", kUnit}}});
    if (!v) return v.error();
    const auto& n = *v;
    auto t = make_tracker_transform({n[0], n[1], n[2]}, glm::dquat(n[6], n[3], n[4], n[5]));
    if (!t) return Error{"--tracker-transform " + text + ": the rotation QX,QY,QZ,QW " + t.error().message};
    return t;
}

Result<TrackerTransform> make_tracker_transform(const glm::dvec3& translation_m, const glm::dquat& rotation) {
    const double len = glm::length(rotation);
    if (!(std::abs(len - 1.0) <= 1e-3))
        return Error{"must be a unit quaternion (its length is " + std::to_string(len) + ")"};
    return TrackerTransform{translation_m, glm::normalize(rotation)};
}

Result<ControllerMap> load_controller_map(const std::string& path) {
    auto text = read_input_file(path, 1 << 20);
    if (!text) return Error{"--controller-map: " + text.error().message};
    if (auto deep = check_json_nesting(*text, path, 16); !deep)
        return Error{"--controller-map: " + deep.error().message};
    nlohmann::json j;
    try {
        j = nlohmann::json::parse(*text);
    } catch (const nlohmann::json::exception& e) {
        return Error{"--controller-map " + path + ": not JSON: " + one_line(e.what())};
    }
    if (!j.is_object()) return Error{"--controller-map " + path + ": expected an object with \"buttons\" and \"axes\""};
    ControllerMap m;
    for (const auto& [key, value] : j.items()) {
        if (key != "buttons" && key != "axes")
            return Error{"--controller-map " + path + ": unknown key \"" + key + "\" (expected buttons, axes)"};
        if (!value.is_object()) return Error{"--controller-map " + path + ": \"" + key + "\" must be an object"};
        for (const auto& [index, control] : value.items()) {
            int i = -1;
            if (!vergence::parse_whole(index, i) || i > 255)
                return Error{"--controller-map " + path + ": " + key + " \"" + index +
                             "\": expected the device's number of it, 0 to 255"};
            if (!control.is_string())
                return Error{"--controller-map " + path + ": " + key + " " + index + ": expected a control's name"};
            const std::string name = control.get<std::string>();
            // A button may be a trigger: the generic pad reads its triggers from buttons 7 and 8.
            const bool ok = key == "buttons"
                                ? devices::gamepad_button(name) || name == "lefttrigger" || name == "righttrigger"
                                : devices::gamepad_axis(name).has_value();
            if (!ok)
                return Error{"--controller-map " + path + ": " + key + " " + index + ": \"" + name +
                             "\" is not a gamepad " + (key == "buttons" ? "button (or trigger)" : "axis") +
                             " (docs/DEVICES.md, \"The standard gamepad vocabulary\")"};
            (key == "buttons" ? m.buttons : m.axes)[i] = name;
        }
    }
    return m;
}

const std::vector<std::uint8_t>& net_gamepad_descriptor() {
    static const std::vector<std::uint8_t> d = {
        0x05, 0x01,  // Usage Page (Generic Desktop)
        0x09, 0x05,  // Usage (Gamepad)
        0xa1, 0x01,  // Collection (Application)
        0x16, 0x01, 0x80,  //   Logical Minimum (-32767)
        0x26, 0xff, 0x7f,  //   Logical Maximum (32767)
        0x75, 0x10,  //   Report Size (16)
        0x95, 0x08,  //   Report Count (8)
        0x09, 0x30, 0x09, 0x31, 0x09, 0x32, 0x09, 0x33,  //   Usage (X), (Y), (Z), (Rx)
        0x09, 0x34, 0x09, 0x35, 0x09, 0x36, 0x09, 0x37,  //   Usage (Ry), (Rz), (Slider), (Dial)
        0x81, 0x02,  //   Input (Data, Variable, Absolute)
        0x05, 0x09,  //   Usage Page (Button)
        0x19, 0x01,  //   Usage Minimum (1)
        0x29, 0x20,  //   Usage Maximum (32)
        0x15, 0x00,  //   Logical Minimum (0)
        0x25, 0x01,  //   Logical Maximum (1)
        0x75, 0x01,  //   Report Size (1)
        0x95, 0x20,  //   Report Count (32)
        0x81, 0x02,  //   Input (Data, Variable, Absolute)
        0xc0,  // End Collection
    };
    return d;
}

Result<GamepadPlacement> place_controls(const ControllerMap& map, int buttons, int axes) {
    GamepadPlacement p;
    std::array<bool, kPadButtons + 1> button_taken{};
    std::array<bool, kPadAxes> axis_taken{};
    // A mapped control goes where the numbered table reads it (devices/gamepad.h).
    for (const auto& [index, control] : map.buttons) {
        int hid = 0;
        for (const auto& b : devices::numbered_gamepad_table())
            if (b.control == control && b.sign == 0 && starts(std::string(b.channel), "button "))
                hid = std::stoi(std::string(b.channel.substr(7)));
        if (hid == 0)
            return Error{"--controller-map: button " + std::to_string(index) + " as \"" + control +
                         "\": a network controller has no hat for the dpad; map it to a button of its own"};
        if (button_taken[hid]) return Error{"--controller-map: two buttons are \"" + control + "\""};
        button_taken[hid] = true;
        p.buttons[index] = hid;
    }
    for (const auto& [index, control] : map.axes) {
        int slot = -1;
        for (const auto& b : devices::numbered_gamepad_table())
            if (b.control == control)
                for (int s = 0; s < kPadAxes; ++s)
                    if (b.channel == kAxisNames[s]) slot = s;
        if (slot < 0)
            return Error{"--controller-map: axis " + std::to_string(index) + " as \"" + control +
                         "\": a network controller's triggers are buttons; map it to a stick's axis"};
        if (axis_taken[slot]) return Error{"--controller-map: two axes are \"" + control + "\""};
        axis_taken[slot] = true;
        p.axes[index] = slot;
    }
    // The rest in order, into what is free.
    int next_button = 1, next_axis = 0;
    for (int i = 0; i < buttons; ++i) {
        if (p.buttons.count(i)) continue;
        while (next_button <= kPadButtons && button_taken[next_button]) ++next_button;
        if (next_button > kPadButtons) break;
        button_taken[next_button] = true;
        p.buttons[i] = next_button;
    }
    for (int i = 0; i < axes; ++i) {
        if (p.axes.count(i)) continue;
        while (next_axis < kPadAxes && axis_taken[next_axis]) ++next_axis;
        if (next_axis >= kPadAxes) break;
        axis_taken[next_axis] = true;
        p.axes[i] = next_axis;
    }
    return p;
}

namespace {

using devices::net::NetEvent;

// One device of the source: a flag's tracker, hand or controller.
struct Entry {
    devices::DeviceDescriptor descriptor;
    std::optional<int> sensor;  // the sensor, body or flystick it reads; none: every one (a VRPN controller)
    std::unique_ptr<PoseFeed> pose;  // a tracker or hand
    std::unique_ptr<HidFeed> pad;  // a controller
    GamepadPlacement placement;
    std::array<bool, kPadButtons + 1> pressed{};  // HID button numbers
    std::array<double, kPadAxes> axis{};
    std::vector<std::uint8_t> last_report;
    std::atomic<bool> untracked{false};  // set by the client's thread, read by the hub's
    std::string status;  // as last set (the hub's thread)
};

// One server (or DTrack port) and the entries read from it.
struct Client {
    std::string key;
    std::vector<Entry*> entries;
    std::unique_ptr<devices::net::VrpnClient> vrpn;
    std::unique_ptr<devices::net::DtrackReceiver> dtrack;
};

std::vector<std::uint8_t> pad_report(const Entry& e) {
    std::vector<std::uint8_t> r(2 * kPadAxes + kPadButtons / 8, 0);
    for (int a = 0; a < kPadAxes; ++a) {
        const auto v = static_cast<std::int16_t>(std::lround(std::clamp(e.axis[a], -1.0, 1.0) * 32767.0));
        r[2 * a] = static_cast<std::uint8_t>(static_cast<std::uint16_t>(v) & 0xff);
        r[2 * a + 1] = static_cast<std::uint8_t>(static_cast<std::uint16_t>(v) >> 8);
    }
    for (int b = 1; b <= kPadButtons; ++b)
        if (e.pressed[b]) r[2 * kPadAxes + (b - 1) / 8] |= static_cast<std::uint8_t>(1u << ((b - 1) % 8));
    return r;
}

class NetSource final : public devices::DeviceSource {
public:
    explicit NetSource(TrackerTransform transform) : transform_(transform) {}
    ~NetSource() override {
        for (auto& c : clients_) {  // their threads stop before the entries they feed go
            c->vrpn.reset();
            c->dtrack.reset();
        }
    }
    std::string_view name() const override { return "net"; }
    // Each frame: the hotplug events, and each device's status from what its client has seen
    // (a lost body, malformed reports skipped), set here, off the clients' threads.
    std::vector<devices::HotplugEvent> poll(Time) override {
        for (const auto& c : clients_) {
            const bool malformed = (c->vrpn     ? c->vrpn->stats()
                                    : c->dtrack ? c->dtrack->stats()
                                                : devices::net::NetStats{})
                                       .malformed > 0;
            for (Entry* e : c->entries) {
                const std::string status = e->untracked ? "not tracked"
                                           : malformed  ? "skipping malformed reports (vergence devices counts them)"
                                                        : "";
                if (status == e->status) continue;
                e->status = status;
                if (e->pose) e->pose->set_status(status);
                if (e->pad) e->pad->set_status(status);
            }
        }
        const std::lock_guard lock(mutex_);
        std::vector<devices::HotplugEvent> out;
        out.swap(pending_);
        return out;
    }
    Result<devices::Transport> open(const devices::DeviceDescriptor& d) override {
        for (const auto& e : entries_)
            if (e->descriptor.path == d.path) return e->pose ? e->pose->transport(d.role) : e->pad->transport();
        return Error{"no such network device: " + d.path};
    }

    Entry& add_entry(const std::string& spec, const std::string& role, std::optional<int> sensor, bool pad,
                     const GamepadPlacement& placement) {
        auto e = std::make_unique<Entry>();
        e->sensor = sensor;
        e->placement = placement;
        devices::DeviceDescriptor& d = e->descriptor;
        // One spec may name a tracker and a controller (a DTrack body and the flystick of the
        // same number): the role keeps their paths apart.
        const std::string path = spec + " (" + role + ")";
        if (pad) {
            devices::HidDeviceInfo info;
            info.path = path;
            info.name = "network controller (" + spec + ")";
            info.bus = 6;  // BUS_VIRTUAL
            e->pad = std::make_unique<HidFeed>(info, net_gamepad_descriptor());
            d = devices::hid_descriptor(info);
            d.usage_page = 0x01;  // Generic Desktop: Gamepad
            d.usage = 0x05;
        } else {
            e->pose = std::make_unique<PoseFeed>();
            d.path = path;
            d.name = "network tracker (" + spec + ")";
            d.transport = devices::TransportKind::pose;
        }
        d.role = role;
        d.source = "net";
        entries_.push_back(std::move(e));
        return *entries_.back();
    }

    Client& client(const std::string& key) {
        for (auto& c : clients_)
            if (c->key == key) return *c;
        clients_.push_back(std::make_unique<Client>());
        clients_.back()->key = key;
        return *clients_.back();
    }

    // On a client's reader thread.
    void on_event(const Client& c, const NetEvent& ev) {
        switch (ev.kind) {
            case NetEvent::Kind::connected:
            case NetEvent::Kind::disconnected: {
                const std::lock_guard lock(mutex_);
                for (const Entry* e : c.entries)
                    pending_.push_back({ev.kind == NetEvent::Kind::connected ? devices::HotplugEvent::Kind::added
                                                                             : devices::HotplugEvent::Kind::removed,
                                        e->descriptor});
                return;
            }
            // A tracker or hand reads a sensor (a DTrack body); a controller every button and
            // channel of its VRPN device, or a DTrack flystick's.
            case NetEvent::Kind::pose:
                for (Entry* e : c.entries)
                    if (e->pose && !ev.flystick && e->sensor == ev.sensor) feed_pose(*e, ev);
                return;
            case NetEvent::Kind::button:
            case NetEvent::Kind::analog:
                for (Entry* e : c.entries)
                    if (e->pad && (!e->sensor || e->sensor == ev.sensor)) feed_pad(*e, ev);
                return;
        }
    }

    std::vector<NetClientStats> stats() const {
        std::vector<NetClientStats> out;
        for (const auto& c : clients_)
            out.push_back({c->key, c->vrpn     ? c->vrpn->stats()
                                   : c->dtrack ? c->dtrack->stats()
                                               : devices::net::NetStats{}});
        return out;
    }

private:
    void feed_pose(Entry& e, const NetEvent& ev) {
        e.untracked = !ev.pose.tracked;
        if (!ev.pose.tracked) return;  // no sample: the tracker has lost the body
        const TrackerTransform& t = transform_;
        devices::PoseReading r;
        r.arrival = ev.arrival;
        r.sample.time = ev.time;
        r.sample.origin = devices::PoseOrigin::exact;
        devices::Pose& p = r.sample.pose;
        p.position = t.rotation * ev.pose.position + t.translation;
        p.orientation = t.rotation * ev.pose.orientation;  // units both (the identity keeps it exact)
        p.validity = devices::kPositionValid | devices::kOrientationValid;
        if (ev.pose.linear_velocity) {
            p.linear_velocity = t.rotation * *ev.pose.linear_velocity;
            p.validity |= devices::kLinearVelocityValid;
        }
        if (ev.pose.angular_velocity) {  // body frame: the same in any space
            p.angular_velocity = *ev.pose.angular_velocity;
            p.validity |= devices::kAngularVelocityValid;
        }
        e.pose->push(r);
    }

    void feed_pad(Entry& e, const NetEvent& ev) {
        if (ev.kind == NetEvent::Kind::button) {
            const auto it = e.placement.buttons.find(ev.index);
            if (it == e.placement.buttons.end()) return;  // beyond the pad's 32 buttons
            e.pressed[it->second] = ev.pressed;
        } else {
            for (std::size_t i = 0; i < ev.values.size(); ++i) {
                const auto it = e.placement.axes.find(static_cast<int>(i));
                if (it != e.placement.axes.end() && std::isfinite(ev.values[i])) e.axis[it->second] = ev.values[i];
            }
        }
        std::vector<std::uint8_t> report = pad_report(e);
        if (report == e.last_report) return;
        e.last_report = report;
        e.pad->push(devices::HidReport{ev.time, std::move(report)});
    }

    TrackerTransform transform_;
    std::mutex mutex_;
    std::vector<devices::HotplugEvent> pending_;
    std::vector<std::unique_ptr<Entry>> entries_;
    std::vector<std::unique_ptr<Client>> clients_;
};

}  // namespace

Result<std::unique_ptr<devices::DeviceSource>> make_net_source(const NetDeviceSpecs& specs, Clock& clock) {
    struct Wanted {
        const char* flag;
        const std::string* spec;
        const char* role;
        bool pad;
    };
    const Wanted wanted[] = {{"--tracker", &specs.tracker, "head", false},
                             {"--hand", &specs.hand, "hand", false},
                             {"--controller", &specs.controller, "controller", true}};
    auto source = std::make_unique<NetSource>(specs.transform);
    bool any = false;
    std::vector<std::pair<Client*, std::variant<devices::net::VrpnAddress, devices::net::DtrackAddress>>> to_start;
    // Where a controller's buttons and axes go on its pad (the map's, or numbered).
    auto placement = place_controls(specs.controller_map.value_or(ControllerMap{}), kPadButtons, kPadAxes);
    if (!placement) return placement.error();
    for (const Wanted& w : wanted) {
        const std::string& spec = *w.spec;
        if (!net_spec(spec)) continue;
        any = true;
        if (starts(spec, "vrpn:")) {
            auto a = devices::net::parse_vrpn_address(spec.substr(5));
            if (!a) return Error{std::string(w.flag) + " " + spec + ": " + a.error().message};
            // A VRPN controller reads every button and channel the device serves.
            const std::optional<int> sensor = w.pad ? std::nullopt : std::optional<int>(a->sensor);
            Entry& e = source->add_entry(spec, w.role, sensor, w.pad, *placement);
            const std::string key =
                "vrpn:" + a->device + "@" + (a->tcp_only ? "tcp://" : "") + a->host + ":" + std::to_string(a->port);
            Client& c = source->client(key);
            if (c.entries.empty()) to_start.push_back({&c, *a});
            c.entries.push_back(&e);
        } else {
            auto a = devices::net::parse_dtrack_address(spec.substr(7));
            if (!a) return Error{std::string(w.flag) + " " + spec + ": " + a.error().message};
            if (!w.pad && std::string(w.flag) == "--hand" && !a->id)
                return Error{"--hand " + spec + ": name the body: dtrack:[ADDR:]PORT#BODY"};
            if (w.pad && !a->id)
                return Error{"--controller " + spec + ": name the flystick: dtrack:[ADDR:]PORT#FLYSTICK"};
            Entry& e = source->add_entry(spec, w.role, a->id.value_or(0), w.pad, *placement);
            const std::string key = "dtrack:" + a->bind + ":" + std::to_string(a->port);
            Client& c = source->client(key);
            if (c.entries.empty()) to_start.push_back({&c, *a});
            c.entries.push_back(&e);
        }
    }
    if (!any) return std::unique_ptr<devices::DeviceSource>();
    NetSource* s = source.get();
    for (auto& [c, address] : to_start) {
        Client* client = c;
        auto sink = [s, client](const NetEvent& ev) { s->on_event(*client, ev); };
        if (const auto* v = std::get_if<devices::net::VrpnAddress>(&address)) {
            auto started = devices::net::VrpnClient::start(*v, clock, sink);
            if (!started) return Error{client->key + ": " + started.error().message};
            client->vrpn = std::move(*started);
        } else {
            auto started =
                devices::net::DtrackReceiver::start(std::get<devices::net::DtrackAddress>(address), clock, sink);
            if (!started) return Error{client->key + ": " + started.error().message};
            client->dtrack = std::move(*started);
        }
    }
    return std::unique_ptr<devices::DeviceSource>(std::move(source));
}

std::vector<NetClientStats> net_client_stats(const devices::DeviceSource& source) {
    const auto* net = dynamic_cast<const NetSource*>(&source);
    return net ? net->stats() : std::vector<NetClientStats>{};
}

}  // namespace vergence::application
