// What a network tracker (VRPN, ART DTrack) hands on from its reader thread: poses, button
// changes and analog values in the tracker's own space, each with its arrival on Vergence's
// timeline and its sample time (the sender's time moved onto the timeline by an OffsetEstimator,
// clock_offset.h), and the connection coming and going. The device layer (application/
// net_devices) makes devices of them; nothing here knows the hub.
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <glm/gtc/quaternion.hpp>
#include <glm/vec3.hpp>

#include "base/time.h"

namespace vergence::devices::net {

struct NetPose {
    glm::dvec3 position{0.0};  // metres, tracker space
    glm::dquat orientation{1, 0, 0, 0};  // tracker space
    std::optional<glm::dvec3> linear_velocity;  // m/s, tracker space (VRPN Velocity reports)
    std::optional<glm::dvec3> angular_velocity;  // rad/s, body frame (VRPN Velocity reports)
    bool tracked = true;  // DTrack: quality >= 0; an untracked body carries no pose
};

struct NetEvent {
    enum class Kind : std::uint8_t {
        connected,  // the peer is there (VRPN: the cookie was accepted; DTrack: a datagram came)
        disconnected,  // it went away (VRPN: the connection dropped; DTrack: silent for 1 s)
        pose,  // `pose` of `sensor` (VRPN sensor, DTrack body or flystick id)
        button,  // button `index` of `sensor` is now `pressed`
        analog,  // every analog channel of `sensor` (VRPN Channel; DTrack flystick controllers)
    } kind = Kind::pose;
    int sensor = 0;
    bool flystick = false;  // DTrack: a flystick's report (flysticks are numbered apart from bodies)
    NetPose pose;
    int index = 0;
    bool pressed = false;
    std::vector<double> values;
    Time time = 0;  // the sample's time on the timeline (strictly increasing per source)
    Time arrival = 0;  // when the socket read it, on the timeline
    std::string detail;  // connected/disconnected: why, for messages
};

// Called on the reader thread, in arrival order.
using NetSink = std::function<void(const NetEvent&)>;

// What a source has seen, for `vergence devices` and a device's status.
struct NetStats {
    std::string state;  // "connecting", "connected", "waiting for the server", "receiving", ...
    std::uint64_t messages = 0;  // VRPN messages or DTrack lines read
    std::uint64_t malformed = 0;  // skipped: truncated, oversized, NaN, missing fields
    std::uint64_t unknown = 0;  // skipped: types or lines it does not read
    std::uint64_t reconnects = 0;
    std::vector<int> sensors;  // sensor or body ids seen, ascending
};

}  // namespace vergence::devices::net
