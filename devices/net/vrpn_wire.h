// VRPN's wire protocol without sockets (docs/VRPN.md; vrpn_Connection.C at
// 893c7496): the 24-byte cookie, the framing of messages (a 24-byte big-endian header whose
// length counts the unpadded payload, the payload padded to a multiple of 8), a framer for
// the TCP byte stream and a splitter for UDP datagrams that carry several messages, the
// system messages that name the peer's senders and types, and the payloads of the tracker,
// button and analog types the client reads. Every decoder answers "malformed" rather than
// trust a length or a count it was given; nothing here blocks or throws on input.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <map>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

#include <glm/gtc/quaternion.hpp>
#include <glm/vec3.hpp>

#include "base/time.h"
#include "devices/net/clock_offset.h"
#include "devices/net/net_reports.h"

namespace vergence::devices::net {

inline constexpr std::size_t kVrpnCookieSize = 24;
inline constexpr std::size_t kVrpnHeaderSize = 24;
inline constexpr std::size_t kVrpnAlign = 8;  // vrpn_ALIGN (vrpn_Connection.h:60)
inline constexpr std::size_t kVrpnMaxMessage = 1 << 20;  // ours: a length beyond it is a framing error
inline constexpr std::size_t kVrpnMaxName = 100;  // cName, NUL included (vrpn_Connection.h:156)
inline constexpr std::string_view kVrpnVersion = "07.38";

// System message types (vrpn_Connection.h:104-108).
inline constexpr std::int32_t kVrpnSenderDescription = -1;
inline constexpr std::int32_t kVrpnTypeDescription = -2;
inline constexpr std::int32_t kVrpnUdpDescription = -3;
inline constexpr std::int32_t kVrpnLogDescription = -4;
inline constexpr std::int32_t kVrpnDisconnectMessage = -5;

using VrpnCookie = std::array<std::uint8_t, kVrpnCookieSize>;

// "vrpn: ver. 07.38  <log mode>" and five NULs; log mode '0' asks for no remote logging.
VrpnCookie make_vrpn_cookie(char log_mode = '0');

enum class VrpnCookieCheck : std::uint8_t { exact, other_minor, refused };
// VRPN compares up to the last '.': the major version "07." must match, a different minor
// is accepted (vrpn_Connection.C:2688-2719).
VrpnCookieCheck check_vrpn_cookie(std::span<const std::uint8_t> cookie);
// The cookie's printable text, for a message saying why it was refused.
std::string vrpn_cookie_text(std::span<const std::uint8_t> cookie);

struct VrpnHeader {
    std::uint32_t length = kVrpnHeaderSize;  // 24 + unpadded payload
    std::uint32_t tv_sec = 0;  // the sender's gettimeofday (unsigned: good until 2106)
    std::int32_t tv_usec = 0;
    std::int32_t sender = 0;
    std::int32_t type = 0;
    std::uint32_t sequence = 0;  // never read by VRPN
};

struct VrpnMessage {
    VrpnHeader header;
    std::vector<std::uint8_t> payload;  // unpadded
};

// The header's time in nanoseconds on the sender's clock.
inline Time vrpn_time_ns(const VrpnHeader& h) {
    return static_cast<Time>(h.tv_sec) * kNanosPerSecond + static_cast<Time>(h.tv_usec) * 1000;
}
// Bytes a message of `length` takes on the wire: the header and its payload padded to 8.
inline std::size_t vrpn_padded_size(std::uint32_t length) {
    return (static_cast<std::size_t>(length) + kVrpnAlign - 1) / kVrpnAlign * kVrpnAlign;
}
// Whether a header's length can be framed: at least the header, at most kVrpnMaxMessage.
inline bool vrpn_length_ok(std::uint32_t length) { return length >= kVrpnHeaderSize && length <= kVrpnMaxMessage; }

// The header of the 24 bytes at `bytes` (big-endian); the caller has checked the size.
VrpnHeader decode_vrpn_header(const std::uint8_t* bytes);

// A message as it goes on the wire: header, payload, zeros up to a multiple of 8.
std::vector<std::uint8_t> encode_vrpn_message(const VrpnHeader& header, std::span<const std::uint8_t> payload);
// SENDER_DESCRIPTION or TYPE_DESCRIPTION (`type` -1 or -2) defining `id` as `name`: the
// header's sender field holds the id, the payload a uint32 strlen+1 and the name with its NUL.
std::vector<std::uint8_t> encode_vrpn_name_description(std::int32_t type, std::int32_t id, std::string_view name,
                                                       std::uint32_t tv_sec, std::int32_t tv_usec);
// UDP_DESCRIPTION: the sender field is the UDP port, the payload the IPv4 address as text with
// its NUL (vrpn_Connection.C:3413-3449).
std::vector<std::uint8_t> encode_vrpn_udp_description(std::uint16_t port, std::string_view ip, std::uint32_t tv_sec,
                                                      std::int32_t tv_usec);
// The default mode's lob datagram: "<ip> <port>" and a NUL (vrpn_Connection.C:2359-2393).
std::vector<std::uint8_t> encode_vrpn_lob(std::string_view ip, std::uint16_t tcp_port);

// Whole messages out of a TCP byte stream fed as it arrives, optionally after the peer's
// cookie. A length below 24 or above kVrpnMaxMessage cannot be framed past: the framer fails
// for good and the connection must be dropped.
class VrpnStreamFramer {
public:
    explicit VrpnStreamFramer(bool cookie_first = true) : cookie_pending_(cookie_first) {}
    void feed(std::span<const std::uint8_t> bytes);
    // The peer's cookie once its 24 bytes have come (then messages follow).
    const std::optional<VrpnCookie>& cookie() const { return cookie_; }
    // The next whole message, if one has come and the framer has not failed.
    std::optional<VrpnMessage> next();
    bool failed() const { return failed_; }
    std::uint32_t bad_length() const { return bad_length_; }  // the length that failed it
    std::size_t buffered() const { return buffer_.size() - start_; }

private:
    std::vector<std::uint8_t> buffer_;
    std::size_t start_ = 0;  // the first byte not yet handed on
    std::optional<VrpnCookie> cookie_;
    bool cookie_pending_;
    bool failed_ = false;
    std::uint32_t bad_length_ = 0;
};

struct VrpnDatagram {
    std::vector<VrpnMessage> messages;
    bool malformed = false;  // the rest of the datagram after `messages` could not be framed
};
// The messages of one UDP datagram (vrpn_Connection.C:3656-3663). A bad length or a message
// running past the end stops the split there; the last message may lack its padding.
VrpnDatagram split_vrpn_datagram(std::span<const std::uint8_t> datagram);

// SENDER_ or TYPE_DESCRIPTION's name: a uint32 strlen+1, then the name and its NUL, at most
// kVrpnMaxName bytes with the NUL and no NUL inside. Empty when malformed.
std::optional<std::string> decode_vrpn_name(std::span<const std::uint8_t> payload);
// UDP_DESCRIPTION's address text (NUL-terminated, at most kVrpnMaxName bytes).
std::optional<std::string> decode_vrpn_udp_description(std::span<const std::uint8_t> payload);

// The peer's ids to names, as its descriptions defined them (ids are local to each side).
class VrpnNameTable {
public:
    static constexpr std::size_t kMaxEntries = 4096;  // a peer defining more is malformed
    bool define(std::int32_t id, std::string name);  // false: a negative id or a full table
    const std::string* find(std::int32_t id) const;
    void clear() { names_.clear(); }

private:
    std::unordered_map<std::int32_t, std::string> names_;
};

inline constexpr std::string_view kVrpnTrackerPosQuat = "vrpn_Tracker Pos_Quat";
inline constexpr std::string_view kVrpnTrackerVelocity = "vrpn_Tracker Velocity";
inline constexpr std::string_view kVrpnTrackerAcceleration = "vrpn_Tracker Acceleration";
inline constexpr std::string_view kVrpnButtonChange = "vrpn_Button Change";
inline constexpr std::string_view kVrpnButtonStates = "vrpn_Button States";
inline constexpr std::string_view kVrpnAnalogChannel = "vrpn_Analog Channel";

inline constexpr std::int32_t kVrpnMaxButtons = 1024;  // ours (vrpn_BUTTON_MAX_BUTTONS is 256)
inline constexpr int kVrpnMaxChannels = 1024;  // ours (vrpn_CHANNEL_MAX is 128)

// Pos_Quat (64 B: int32 sensor, int32 filler, pos xyz, quat x y z w; vrpn_Tracker.C:552-575).
struct VrpnPosQuat {
    std::int32_t sensor = 0;
    glm::dvec3 position{0.0};
    glm::dquat orientation{1, 0, 0, 0};  // as sent (glm stores w, x, y, z)
};
// Velocity or Acceleration (72 B: the same, then a double dt; vrpn_Tracker.C:577-628): the
// linear part and the rotation the quaternion makes in `dt_s` seconds.
struct VrpnTrackerRate {
    std::int32_t sensor = 0;
    glm::dvec3 linear{0.0};
    glm::dquat rotation{1, 0, 0, 0};
    double dt_s = 0;
};
struct VrpnButtonChange {
    std::int32_t button = 0;
    std::int32_t state = 0;  // 0 released, else pressed
};

// Each decoder wants its exact payload (vrpn_Tracker_Remote::handle_change_message checks
// the length so) or, for counted payloads, a count that fits; numbers must be finite and
// sensors, buttons non-negative. Empty when malformed.
std::optional<VrpnPosQuat> decode_vrpn_pos_quat(std::span<const std::uint8_t> payload);
std::optional<VrpnTrackerRate> decode_vrpn_tracker_rate(std::span<const std::uint8_t> payload);
std::optional<VrpnButtonChange> decode_vrpn_button_change(std::span<const std::uint8_t> payload);
std::optional<std::vector<std::int32_t>> decode_vrpn_button_states(std::span<const std::uint8_t> payload);
std::optional<std::vector<double>> decode_vrpn_analog_channel(std::span<const std::uint8_t> payload);

// The angular velocity, rad/s in the body frame, of a Velocity report whose rotation
// `rate.rotation` is made in `rate.dt_s` about the tracker's axes (VRPN's dead reckoning
// applies it on the left: vrpn_Tracker_DeadReckoning.C, sendNewPrediction), for a body whose
// orientation is `orientation`. Empty when dt is not positive, the quaternion not a unit, or
// the rate beyond a double.
std::optional<glm::dvec3> vrpn_angular_velocity(const VrpnTrackerRate& rate, const glm::dquat& orientation);
// `q` made a unit quaternion (kept as it is when it is one to a double's rounding); empty for
// a zero one.
std::optional<glm::dquat> unit_quaternion(const glm::dquat& q);

// One connection's reading of one device (the sender `device`): keeps the peer's name tables
// from its descriptions, skips every other device's traffic (there is no subscription), and
// turns the device's reports into NetEvents: Pos_Quat as poses, Velocity as the sensor's last
// pose with its velocities (none before a Pos_Quat), Acceleration read and skipped, button
// Change, button States as the buttons that changed (all of them the first time), analog
// Channel. Times are the header's put on the timeline by one OffsetEstimator, strictly after
// `after` (the last time of an earlier connection). Sockets are the caller's.
class VrpnDeviceReader {
public:
    explicit VrpnDeviceReader(std::string device, Time after = INT64_MIN);
    // Reads a message that arrived at `arrival`, appending what it hands on to `out` and
    // counting it in `stats` (messages; malformed or unknown if skipped; sensors seen).
    void read(const VrpnMessage& m, Time arrival, std::vector<NetEvent>& out, NetStats& stats);
    Time last_time() const { return last_time_; }

private:
    void place(NetEvent& e, const VrpnHeader& h, Time arrival, std::vector<NetEvent>& out, NetStats& stats);
    void read_device(const VrpnMessage& m, std::string_view type, Time arrival, std::vector<NetEvent>& out,
                     NetStats& stats);

    std::string device_;
    VrpnNameTable senders_, types_;
    OffsetEstimator estimator_;
    Time last_time_;
    std::vector<std::int32_t> buttons_;
    bool have_states_ = false;
    std::map<std::int32_t, VrpnPosQuat> last_pose_;  // what a Velocity report goes with
};

}  // namespace vergence::devices::net
