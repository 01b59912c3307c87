// ART DTrack2's UDP ASCII output: the parser of one datagram and a receiver that binds a UDP
// port and hands each body's and flystick's reports on as NetEvents (net_reports.h).
// Grammar as DTrack's SDK and VRPN's vrpn_Tracker_DTrack read it: lines separated by CR LF,
// each starting with its keyword; `fr` the frame counter, `ts` the timestamp (seconds since
// midnight, UTC), `6dcal` the number of calibrated bodies, `6d` the standard bodies
// ([id qu][sx sy sz eta theta phi][b0 ... b8]: quality, position in mm, Euler angles in
// degrees, rotation matrix column by column), `6df2` the flysticks (their count, then
// [id qu nbt nct][sx sy sz][b0 ... b8][bt ... ct ...]: buttons as bit words, controllers
// -1..1), `3d` markers (counted), and any other line skipped with a count.
// Sources: ART's DTrack2 user manual, Technical Appendix B.2 ("Output of Measurement Data via
// Ethernet"), DTrackSDK's DTrackParser.cpp and VRPN's vrpn_Tracker_DTrack.C.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <glm/gtc/quaternion.hpp>
#include <glm/mat3x3.hpp>
#include <glm/vec3.hpp>

#include "base/clock.h"
#include "base/result.h"
#include "devices/net/net_reports.h"

namespace vergence::devices::net {

struct DtrackBody {
    int id = 0;  // as DTrack numbers them (from 0)
    double quality = 0;  // below 0: not tracked
    glm::dvec3 position_mm{0.0};
    glm::dmat3 rotation{1.0};  // DTrack's b0..b8, column by column (glm's column order); identity when untracked
};

struct DtrackFlystick {
    int id = 0;
    double quality = 0;
    glm::dvec3 position_mm{0.0};
    glm::dmat3 rotation{1.0};
    std::vector<bool> buttons;  // nbt of them, button 0 first
    std::vector<double> controllers;  // nct of them, -1..1
};

struct DtrackFrame {
    std::optional<std::uint64_t> frame;  // fr
    std::optional<double> timestamp_s;  // ts
    std::optional<int> calibrated_bodies;  // 6dcal
    std::vector<DtrackBody> bodies;  // 6d
    std::vector<DtrackFlystick> flysticks;  // 6df2
    int markers = 0;  // 3d
    int lines = 0;  // non-empty lines read, of every kind
    int skipped_lines = 0;  // lines of other kinds (6dmt, 6dmt2, 6dj, gl, 6di, ...)
    int malformed_lines = 0;  // lines of a known kind that did not parse (skipped)
};

// Parses one datagram. A malformed line (a missing bracket or field, an extra one, a count
// that disagrees with the blocks or is absurd, a number that is not one, NaN or infinite, a
// tracked target whose matrix is no rotation) is counted and skipped; the rest of the
// datagram still counts. Flystick i of a 6df2 line must have id i, as in DTrack's SDK.
DtrackFrame parse_dtrack(std::string_view datagram);

// The unit quaternion of a rotation matrix (Shepperd's method: from the largest of w, x, y, z,
// so that no square root of a small difference is taken), re-normalised, w >= 0.
glm::dquat rotation_quaternion(const glm::dmat3& rotation);

// After "dtrack:": [ADDR:]PORT[#ID] (ADDR default 127.0.0.1, an IPv4 address; 0.0.0.0 for
// every interface).
struct DtrackAddress {
    std::string bind = "127.0.0.1";
    std::uint16_t port = 0;
    std::optional<int> id;  // the body or flystick
};
Result<DtrackAddress> parse_dtrack_address(std::string_view spec);

class DtrackReceiver {
public:
    // Binds the port (an error naming the address if it cannot) and reads datagrams on a
    // thread of its own: each body's pose (millimetres made metres, the rotation matrix made
    // a quaternion; an untracked body a pose event with tracked false) and each flystick's
    // pose, button changes and controllers go to `sink` (a body of the 6dcal count that the 6d
    // line leaves out, as DTrack does with one it cannot see, a pose event with tracked false);
    // times on `clock`, from `ts` through an OffsetEstimator where the datagram has one, else
    // the arrival. `sensor` is the body's
    // id for 6d and the flystick's for 6df2 (both count from 0), a flystick's events marked
    // `flystick` (stats' sensors lists both kinds' ids).
    // Every body and flystick is handed on; address.id is for whoever makes a device of them.
    static Result<std::unique_ptr<DtrackReceiver>> start(const DtrackAddress& address, Clock& clock, NetSink sink);
    ~DtrackReceiver();
    DtrackReceiver(const DtrackReceiver&) = delete;
    DtrackReceiver& operator=(const DtrackReceiver&) = delete;

    NetStats stats() const;
    std::uint16_t port() const;  // the bound port (when 0 was asked for, the one given)

    struct Impl;

private:
    explicit DtrackReceiver(std::unique_ptr<Impl> impl);
    std::unique_ptr<Impl> impl_;
};

}  // namespace vergence::devices::net
