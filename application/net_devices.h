// Network trackers as the run's devices (issue 17): `--tracker`, `--hand` and `--controller`
// given as vrpn:NAME@HOST[:PORT][#SENSOR], vrpn:NAME@tcp://HOST:PORT[#SENSOR] or
// dtrack:[ADDR:]PORT[#ID] (devices/net). Each flag is one device of a source of its own: a
// tracker's or hand's sensor (a DTrack body) as a pose stream, a controller's buttons and
// analog channels (a flystick's buttons and joystick) as a HID gamepad, so that the hub's
// drivers read them and recordings keep them as TUM and hid-recorder streams. A device comes
// when its server (or its DTrack data) does and goes when it goes, as a hotplug. Every pose is
// mapped from the tracker's space into tracking space by --tracker-transform; a controller's
// buttons and axes are numbered as the device numbers them unless --controller-map says which
// gamepad control each is.
#pragma once

#include <array>
#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <glm/gtc/quaternion.hpp>
#include <glm/vec3.hpp>

#include "base/clock.h"
#include "base/result.h"
#include "devices/device.h"
#include "devices/net/net_reports.h"

namespace vergence::application {

// vrpn: or dtrack:
bool net_spec(const std::string& spec);

// --tracker-transform TX,TY,TZ,QX,QY,QZ,QW: a tracker-space pose p becomes R p + t in
// tracking space (metres), its orientation R q.
struct TrackerTransform {
    glm::dvec3 translation{0.0};
    glm::dquat rotation{1, 0, 0, 0};
};
Result<TrackerTransform> parse_tracker_transform(const std::string& text);
// The same from its numbers (a display file's tracker_transform): the rotation must be a unit
// quaternion within 1e-3, and is normalized; an error says so and gives its length.
Result<TrackerTransform> make_tracker_transform(const glm::dvec3& translation_m, const glm::dquat& rotation);

// --controller-map FILE.json (docs/FORMATS.md): {"buttons": {"0": "a", ...}, "axes": {"0":
// "leftx", ...}}: the gamepad control each of the device's buttons and analog channels is.
struct ControllerMap {
    std::map<int, std::string> buttons, axes;
};
Result<ControllerMap> load_controller_map(const std::string& path);

// The gamepad a network controller is made: 32 buttons and 8 16-bit axes (X, Y, Z, Rx, Ry, Rz,
// Slider, Dial) in a 20-byte report; the generic HID driver names them "button 1".. and x, y,
// z, rx, ry, rz, slider, dial, and its numbered table (devices/gamepad.h) is the vocabulary.
const std::vector<std::uint8_t>& net_gamepad_descriptor();
// Where each of the device's buttons and analog channels goes: HID button numbers (1..32) and
// axis slots (0..7); unmapped ones take the free ones in order (without a map: button i is
// HID button i + 1, channel j axis slot j). An error names a control the map cannot place.
struct GamepadPlacement {
    std::map<int, int> buttons, axes;
};
Result<GamepadPlacement> place_controls(const ControllerMap& map, int buttons, int axes);

struct NetDeviceSpecs {
    std::string tracker, hand, controller;  // empty, or a vrpn:/dtrack: spec
    TrackerTransform transform;
    std::optional<ControllerMap> controller_map;
};

// The source of the network devices the specs name (nullptr when none does): the clients are
// started (a host that does not resolve, a port that cannot be bound: an error), and their
// devices come as the data does.
Result<std::unique_ptr<devices::DeviceSource>> make_net_source(const NetDeviceSpecs& specs, Clock& clock);

// What each client of a network source has seen (`vergence devices`): its server or port, its
// state, the sensors (bodies, flysticks) seen and its counts. Empty for another source.
struct NetClientStats {
    std::string address;  // "vrpn:Tracker0@127.0.0.1:3883", "dtrack:127.0.0.1:5000"
    devices::net::NetStats stats;
};
std::vector<NetClientStats> net_client_stats(const devices::DeviceSource& source);

}  // namespace vergence::application
