// A VRPN client (docs/VRPN.md has the protocol facts it follows): one named
// device on one server, in either of VRPN's connection modes, read by a thread of its own
// that drains every socket continuously (a VRPN server blocks every client when one stops
// reading), reconnecting when the server goes away and comes back. It hands on the device's
// tracker reports (Pos_Quat, Velocity; Acceleration read and skipped), button changes (Change,
// and States as the changes they amount to) and analog channels (Channel) as NetEvents. The
// protocol itself, sockets aside, is vrpn_wire.h (VrpnDeviceReader says what each report
// becomes).
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <string_view>

#include "base/clock.h"
#include "base/result.h"
#include "devices/net/net_reports.h"

namespace vergence::devices::net {

inline constexpr std::uint16_t kVrpnDefaultPort = 3883;

// VRPN's own address forms, after "vrpn:": NAME@HOST[:PORT] (the default mode: the client
// listens on TCP, lobs a UDP datagram to the server's port, the server connects back, and the
// low-latency reports come over UDP once the client describes its UDP port) or
// NAME@tcp://HOST:PORT (one TCP connection, nothing over UDP); then an optional #SENSOR
// (default 0, for the tracker forms). HOST is a name or an IPv4 address (VRPN is IPv4 only).
struct VrpnAddress {
    std::string device;  // the sender name: "Tracker0"
    std::string host;
    std::uint16_t port = kVrpnDefaultPort;
    bool tcp_only = false;
    int sensor = 0;
    bool sensor_given = false;
};
// An error says what is wrong with `spec` and the forms that are right.
Result<VrpnAddress> parse_vrpn_address(std::string_view spec);

class VrpnClient {
public:
    // Resolves the host (an error if it cannot), then connects in the background: events go
    // to `sink` from the reader thread, times on `clock` (a steady clock). The listening
    // socket of the default mode binds the local address that routes to the server (loopback
    // for a local server), never every interface.
    static Result<std::unique_ptr<VrpnClient>> start(const VrpnAddress& address, Clock& clock, NetSink sink);
    ~VrpnClient();  // stops the thread and closes the sockets
    VrpnClient(const VrpnClient&) = delete;
    VrpnClient& operator=(const VrpnClient&) = delete;

    // The state ("waiting for the server to connect back ...", "receiving ...", "disconnected:
    // why; retrying in ..."), the counts, and reconnects: connections made after the first.
    NetStats stats() const;

    struct Impl;

private:
    explicit VrpnClient(std::unique_ptr<Impl> impl);
    std::unique_ptr<Impl> impl_;
};

}  // namespace vergence::devices::net
