// A VRPN server for integration tests, written from the protocol facts in
// shared/protocols/VRPN.md (measured against VRPN 07.38's vrpn_server), never from a client's
// code. It serves scripted devices on 127.0.0.1:port, TCP and UDP on the same number, in both
// of VRPN's connection modes: a client that connects to TCP (dev@tcp://host:port; no UDP ever),
// and a client that lobs "<ip> <port>\0" to UDP, to which the peer connects back over TCP.
//
// Wire facts it follows (VRPN.md "Wire protocol"): 24-byte cookie "vrpn: ver. 07.38", two
// spaces, log mode '0', 5 NUL; a client's cookie is accepted when its major version ("07.")
// matches and dropped otherwise. After the cookie: UDP_DESCRIPTION (lob mode only), then every
// sender description, then every type description. Messages are big-endian, length = 24 +
// unpadded payload, payload padded to 8 with non-zero junk, header time from gettimeofday, a
// sequence counter per connection and channel. LOW_LATENCY traffic (Pos_Quat, Velocity, analog
// Channel) goes to the UDP port a client names in its UDP_DESCRIPTION, several messages to a
// datagram; reliable traffic (descriptions, button Change and States, pong) always on TCP.
// There is no subscription: every connection gets every device.
//
// Like VRPN, a TCP send blocks while a client does not read (VRPN.md pitfall 2): the peer
// stalls with it, visibly, and drops that client only after send_timeout_s.
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "base/result.h"

namespace vergence::test {

// One sensor's pose as VRPN carries it: metres, quaternion x, y, z, w (VRPN's order).
struct VrpnSensorPose {
    std::array<double, 3> pos{};
    std::array<double, 4> quat{0, 0, 0, 1};
};

// A sensor's pose at t_s seconds after the peer started serving.
using VrpnPoseScript = std::function<VrpnSensorPose(int sensor, double t_s)>;

// A known motion for scripted sensors: sensor s runs on a circle of radius_m about the z axis
// at height base_z_m + s * spacing_m, at orbit_hz revolutions per second, starting at +x with
// phase s * phase_step_rad, and turns about z at spin_hz revolutions per second from identity.
struct VrpnCircleMotion {
    double radius_m = 0.5;
    double orbit_hz = 0.25;
    double spin_hz = 0.5;
    double base_z_m = 1.0;
    double spacing_m = 0.1;
    double phase_step_rad = 0.0;
    VrpnSensorPose at(int sensor, double t_s) const;
};

struct VrpnTrackerConfig {
    std::string name = "Tracker0";  // the sender name (the part of Tracker0@host before '@')
    int sensors = 1;
    double rate_hz = 100;  // reports per second per sensor (one tick sends every sensor)
    VrpnPoseScript pose;  // empty: VrpnCircleMotion{}
    // Also a Velocity report per sensor per tick: vel and the delta quaternion over dt = 1/rate,
    // both by finite difference of the script (pose(t + dt) against pose(t)).
    bool velocity = false;
};

struct VrpnButtonEvent {
    double t_s = 0;  // seconds after the peer started serving
    int button = 0;
    int state = 0;  // 1 pressed, 0 released
};

struct VrpnButtonConfig {
    std::string name = "Button0";
    int buttons = 4;
    std::vector<VrpnButtonEvent> script;  // Change messages at these times (any order)
};

struct VrpnAnalogConfig {
    std::string name = "Analog0";
    int channels = 2;
    double rate_hz = 50;
    // The channel values at t_s; empty: channel i = i + sin(2 pi 0.5 t_s).
    std::function<std::vector<double>(double t_s)> values;
};

struct VrpnPeerConfig {
    int port = 0;  // 0: a free port, the same number free for TCP and UDP
    std::vector<VrpnTrackerConfig> trackers;
    std::vector<VrpnButtonConfig> buttons;
    std::vector<VrpnAnalogConfig> analogs;
    std::string log_path;  // what was sent, one line a message (see VrpnPeer); empty: none
    // Malformed messages among the good ones, every garbage_every_ticks tracker ticks: an
    // unknown type id, a sender description without its NUL, a 40-byte Pos_Quat, a Pos_Quat
    // with NaN position, and on UDP a truncated message and an oversized length at a datagram's
    // end (on TCP those two would leave the stream unparseable for good, so they go on UDP only).
    bool garbage = false;
    int garbage_every_ticks = 10;
    // Sends "vrpn: ver. 08.00" and does not judge the client's cookie, so that a test sees what
    // the client does with a server of another major version.
    bool wrong_cookie = false;
    double send_timeout_s = 10;  // a TCP send blocked this long drops that client
    int send_buffer_bytes = 0;  // SO_SNDBUF of each connection; 0: the system's (tests of a stall)
};

// The peer runs on its own thread from start() until stop() or destruction.
//
// Log lines (times: header time as sec.usec, then t_s, the script time, %.17g; doubles %.17g):
//   pos_quat SEC.USEC T_S NAME SENSOR X Y Z QX QY QZ QW
//   velocity SEC.USEC T_S NAME SENSOR VX VY VZ DQX DQY DQZ DQW DT
//   button SEC.USEC T_S NAME BUTTON STATE
//   button_states SEC.USEC NAME N S0 S1 ...          (one per new connection)
//   analog SEC.USEC T_S NAME COUNT V0 V1 ...
//   garbage SEC.USEC KIND                            (unknown_type, sender_no_nul, short_pos_quat,
//                                                     nan_pos_quat, truncated, oversized)
//   pong SEC.USEC NAME                               (in answer to a client's ping)
//   connect SEC.USEC tcp|lob ADDR:PORT / drop SEC.USEC ADDR:PORT REASON / udp SEC.USEC ADDR:PORT
//   lob_refused SEC.USEC TEXT / restart SEC.USEC PAUSE_S / listening SEC.USEC PORT
// A device line is written once per message (not once per connection), and only when at least
// one connection got it, so a client's record can be compared with it line for line.
class VrpnPeer {
public:
    static Result<std::unique_ptr<VrpnPeer>> start(VrpnPeerConfig config);
    ~VrpnPeer();  // stop()
    VrpnPeer(const VrpnPeer&) = delete;
    VrpnPeer& operator=(const VrpnPeer&) = delete;

    int port() const;
    // Closes every socket, waits pause_s, listens again on the same port; returns once listening.
    void restart(double pause_s);
    void stop();  // prompt: wakes a send blocked on a client that does not read
    int connections() const;  // connections past the cookie exchange, now
    std::int64_t tracker_ticks() const;  // tracker ticks served to at least one connection

    struct Impl;

private:
    explicit VrpnPeer(std::unique_ptr<Impl> impl);
    std::unique_ptr<Impl> impl_;
};

// The cookie a VRPN 07.38 endpoint sends (24 bytes), or one with another version text
// ("08.00"), for tests that speak to the peer by hand.
std::string vrpn_cookie(const std::string& version = "07.38");

}  // namespace vergence::test
