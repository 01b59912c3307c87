// `vergence devices`: what the hub sees; and the copy of a CAN description a recorded session keeps.
#include <cstdio>
#include <memory>

#include <CLI/CLI.hpp>

#include <nlohmann/json.hpp>

#include <unistd.h>

#include "app/commands.h"
#include "application/net_devices.h"
#include "application/options.h"
#include "application/run_devices.h"
#include "base/text_lines.h"
#include "devices/can/can_device.h"
#include "devices/device_identity.h"
#include "devices/hid/hid_drivers.h"
#include "devices/hid/hidraw_source.h"
#include "devices/usb/libusb_source.h"
#include "devices/usb/xbox360_driver.h"

namespace vergence::app {

using namespace vergence::application;

namespace {

// Every hidraw node hidapi sees, the driver that would take it, and whether this user may
// open it (without opening it).
int list_hid(bool json) {
    VirtualClock clock(0);
    devices::DeviceHub hub(clock, devices::DeviceHub::Mode::pumped);
    for (auto& d : devices::hid::hid_drivers()) hub.add_driver(std::move(d));
    const auto entries = devices::hid::enumerate_hidraw();
    nlohmann::json j = {{"hid", nlohmann::json::array()}};
    if (!json && entries.empty()) std::printf("no hidraw devices\n");
    for (const auto& e : entries) {
        const auto& d = e.descriptor;
        const std::string driver = hub.driver_name(d);
        const bool accessible = ::access(d.path.c_str(), R_OK | W_OK) == 0;
        if (json) {
            j["hid"].push_back({{"path", d.path},
                                {"name", d.name},
                                {"bus", d.bus},
                                {"vendor", d.vendor},
                                {"product", d.product},
                                {"serial", d.serial},
                                {"usage_page", d.usage_page},
                                {"usage", d.usage},
                                {"driver", driver},
                                {"accessible", accessible}});
            continue;
        }
        std::printf("%s  %s  [hid %04x:%04x, usage %04x:%04x]  driver %s%s\n", d.path.c_str(), d.name.c_str(), d.vendor,
                    d.product, d.usage_page, d.usage, driver.empty() ? "none" : driver.c_str(),
                    accessible ? "" : "  (no permission: install udev/70-vergence.rules, see the README)");
    }
    if (json) std::printf("%s\n", j.dump(2).c_str());
    return 0;
}

// Every USB interface libusb sees and the driver that would claim it.
int list_usb(bool json) {
    VirtualClock clock(0);
    devices::DeviceHub hub(clock, devices::DeviceHub::Mode::pumped);
    hub.add_driver(std::make_unique<devices::usb::Xbox360Driver>());
    const auto entries = devices::usb::enumerate_usb();
    nlohmann::json j = {{"usb", nlohmann::json::array()}};
    if (!json && entries.empty()) std::printf("no USB devices\n");
    for (const auto& d : entries) {
        const std::string driver = hub.driver_name(d);
        if (json) {
            j["usb"].push_back({{"path", d.path},
                                {"name", d.name},
                                {"vendor", d.vendor},
                                {"product", d.product},
                                {"serial", d.serial},
                                {"interface", d.interface_number},
                                {"class", d.interface_class},
                                {"subclass", d.interface_subclass},
                                {"protocol", d.interface_protocol},
                                {"driver", driver}});
            continue;
        }
        std::printf("%s  %s  [usb %04x:%04x, interface %u class %02x/%02x/%02x]  driver %s\n", d.path.c_str(),
                    d.name.c_str(), d.vendor, d.product, unsigned{d.interface_number}, unsigned{d.interface_class},
                    unsigned{d.interface_subclass}, unsigned{d.interface_protocol},
                    driver.empty() ? "none" : driver.c_str());
    }
    if (json) std::printf("%s\n", j.dump(2).c_str());
    return 0;
}

// hid, usb: list the hidraw devices, the USB interfaces, and their drivers instead of the
// demo's devices. Network trackers (vrpn:, dtrack:) are given `wait_s` to come, on the steady
// clock, and what each client has seen is listed after the devices.
int run_devices(const RunOptions& o, bool json, bool hid, bool usb, double wait_s) {
    if (hid || usb) {
        if (hid) list_hid(json);
        if (usb) list_usb(json);
        return 0;
    }
    VirtualClock virtual_clock(0);
    SteadyClock steady;
    const bool network = net_spec(o.tracker) || net_spec(o.hand) || net_spec(o.controller);
    Clock& clock = network ? static_cast<Clock&>(steady) : virtual_clock;
    const Time start = clock.now();
    auto devices = make_run_devices(o, clock, !network, start, ViewerRest{});
    if (!devices) return fail(devices.error().message);
    devices->hub->update(start);
    const std::size_t wanted =
        (net_spec(o.tracker) ? 1u : 0u) + (net_spec(o.hand) ? 1u : 0u) + (net_spec(o.controller) ? 1u : 0u);
    for (Time until = start + static_cast<Time>(wait_s * 1e9); network && clock.now() < until;) {
        std::size_t seen = 0;
        for (const auto& d : devices->hub->devices()) seen += d.descriptor.source == "net" ? 1 : 0;
        if (seen == wanted) break;
        clock.sleep_until(clock.now() + 20'000'000);
        devices->hub->update(clock.now());
    }
    const std::vector<NetClientStats> network_stats =
        devices->net ? net_client_stats(*devices->net) : std::vector<NetClientStats>{};
    for (const std::string& m : devices->hub->take_messages()) std::fprintf(stderr, "vergence: %s\n", m.c_str());
    const auto list = devices->hub->devices();
    if (json) {
        nlohmann::json j = {{"devices", nlohmann::json::array()}};
        for (const auto& d : list) {
            nlohmann::json channels = nlohmann::json::array();
            for (const auto& c : d.channels)
                channels.push_back({{"kind", std::string(devices::channel_kind_name(c.kind))},
                                    {"name", c.name},
                                    {"unit", c.unit},
                                    {"min", c.min},
                                    {"max", c.max}});
            nlohmann::json entry;
            devices::for_each_identity_field(d.descriptor, "transport",
                                             [&](std::string_view k, const auto& v) { entry[std::string(k)] = v; });
            entry["source"] = d.descriptor.source;
            entry["driver"] = d.driver;
            entry["state"] = "connected";
            entry["channels"] = channels;
            entry["samples"] = d.samples;
            entry["overflows"] = d.overflows;
            j["devices"].push_back(std::move(entry));
        }
        if (network) {
            j["network"] = nlohmann::json::array();
            for (const auto& n : network_stats)
                j["network"].push_back({{"address", n.address},
                                        {"state", n.stats.state},
                                        {"sensors", n.stats.sensors},
                                        {"messages", n.stats.messages},
                                        {"malformed", n.stats.malformed},
                                        {"unknown", n.stats.unknown},
                                        {"reconnects", n.stats.reconnects}});
        }
        std::printf("%s\n", j.dump(2).c_str());
        return 0;
    }
    if (list.empty()) std::printf("no devices\n");
    for (const auto& d : list) {
        std::printf("%s  %s  [%s %04x:%04x%s%s]  driver %s, connected\n", d.descriptor.path.c_str(),
                    d.descriptor.name.c_str(),
                    std::string(devices::transport_kind_name(d.descriptor.transport)).c_str(), d.descriptor.vendor,
                    d.descriptor.product, d.descriptor.serial.empty() ? "" : " serial ", d.descriptor.serial.c_str(),
                    d.driver.c_str());
        std::string ch;
        for (const auto& c : d.channels) ch += (ch.empty() ? "" : ", ") + c.name;
        std::printf("    role %s; channels: %s\n", d.descriptor.role.empty() ? "-" : d.descriptor.role.c_str(),
                    ch.c_str());
    }
    for (const auto& n : network_stats) {
        std::string sensors;
        for (int id : n.stats.sensors) sensors += (sensors.empty() ? "" : " ") + std::to_string(id);
        std::printf(
            "%s: %s; sensors seen: %s; %llu messages, %llu malformed, %llu skipped, %llu reconnects\n",
            n.address.c_str(), n.stats.state.c_str(), sensors.empty() ? "none" : sensors.c_str(),
            static_cast<unsigned long long>(n.stats.messages), static_cast<unsigned long long>(n.stats.malformed),
            static_cast<unsigned long long>(n.stats.unknown), static_cast<unsigned long long>(n.stats.reconnects));
    }
    return 0;
}

}  // namespace

Command add_devices_command(CLI::App& cli) {
    struct State {
        bool json = false, hid = false, usb = false;
        RunOptions options;
        std::string session;
        double wait_s = 2.0;
    };
    auto s = std::make_shared<State>();
    s->options.tracker = "sim:still";
    auto* dv = cli.add_subcommand("devices", "List the devices the hub sees");
    dv->add_flag("--json", s->json, "Print JSON");
    dv->add_option("--tracker", s->options.tracker,
                   "Head tracker: sim:still, sim:orbit, sim:wobble, vrpn:NAME@HOST[:PORT][#SENSOR], "
                   "vrpn:NAME@tcp://HOST:PORT[#SENSOR], dtrack:[ADDR:]PORT[#BODY]")
        ->capture_default_str();
    dv->add_option("--hand", s->options.hand, "A tracked hand: vrpn:..., dtrack:...#BODY");
    dv->add_option("--controller", s->options.controller,
                   "A controller: sim:SCRIPT, vrpn:NAME@HOST[:PORT], dtrack:[ADDR:]PORT#FLYSTICK");
    dv->add_option("--wait", s->wait_s, "Seconds network trackers are given to appear (default 2)")
        ->check(CLI::Range(0.0, 60.0));
    dv->add_option("--session", s->session, "A recorded session's devices");
    dv->add_flag("--hid", s->hid, "List the HID devices (hidraw) and the driver each would get");
    dv->add_flag("--usb", s->usb, "List the USB interfaces (libusb) and the driver each would get");
    return {dv, [s] {
                if (!s->session.empty()) {
                    if (auto st = check_session_folder("--session " + s->session, s->session); !st)
                        return fail(st.error().message);
                    s->options.tracker = "replay:" + s->session;
                }
                return run_devices(s->options, s->json, s->hid, s->usb, s->wait_s);
            }};
}

}  // namespace vergence::app
