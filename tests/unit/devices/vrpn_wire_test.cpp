// VRPN's wire protocol (devices/net/vrpn_wire.h) against byte layouts written out by hand from
// docs/VRPN.md: the cookie and its version check, a Pos_Quat message with its
// header, padding to 8 that is not counted in the length, two messages in one datagram, a
// message split across TCP reads, the name descriptions and UDP_DESCRIPTION, the payloads, the
// device reader's filtering by sender and its counts of what it skips; and parse_vrpn_address.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <numbers>
#include <string>
#include <vector>

#include "devices/net/vrpn_client.h"
#include "devices/net/vrpn_wire.h"

namespace vergence::devices::net {
namespace {

using Bytes = std::vector<std::uint8_t>;

// Big-endian words and doubles, written here by shifting (not with the code under test).
void be32(Bytes& b, std::uint32_t v) {
    for (int s = 24; s >= 0; s -= 8) b.push_back(static_cast<std::uint8_t>(v >> s));
}
void bef64(Bytes& b, double d) {
    std::uint64_t v;
    std::memcpy(&v, &d, 8);
    for (int s = 56; s >= 0; s -= 8) b.push_back(static_cast<std::uint8_t>(v >> s));
}
void text(Bytes& b, std::string_view s) { b.insert(b.end(), s.begin(), s.end()); }
Bytes cat(std::initializer_list<Bytes> parts) {
    Bytes out;
    for (const Bytes& p : parts) out.insert(out.end(), p.begin(), p.end());
    return out;
}

// A message: header (length = 24 + payload, sec, usec, sender, type, sequence), payload,
// then `pad` (VRPN leaves the padding uncleared: fill it with 0xAA to show it is ignored).
Bytes message(std::uint32_t sec, std::uint32_t usec, std::int32_t sender, std::int32_t type, const Bytes& payload,
              std::uint8_t pad = 0xAA) {
    Bytes b;
    be32(b, static_cast<std::uint32_t>(24 + payload.size()));
    be32(b, sec);
    be32(b, usec);
    be32(b, static_cast<std::uint32_t>(sender));
    be32(b, static_cast<std::uint32_t>(type));
    be32(b, 9);
    b.insert(b.end(), payload.begin(), payload.end());
    while (b.size() % 8 != 0) b.push_back(pad);
    return b;
}
Bytes name_payload(std::string_view name) {
    Bytes b;
    be32(b, static_cast<std::uint32_t>(name.size() + 1));
    text(b, name);
    b.push_back(0);
    return b;
}
Bytes pos_quat(std::int32_t sensor, double x, double y, double z, double qx, double qy, double qz, double qw) {
    Bytes b;
    be32(b, static_cast<std::uint32_t>(sensor));
    be32(b, static_cast<std::uint32_t>(sensor));  // the filler: a copy of the sensor
    for (double v : {x, y, z, qx, qy, qz, qw}) bef64(b, v);
    return b;
}
Bytes cookie_bytes(std::string_view version) {
    Bytes b;
    text(b, "vrpn: ver. ");
    text(b, version);
    text(b, "  0");
    b.resize(24, 0);
    return b;
}

TEST(VrpnCookie, IsTheVersionTwoSpacesTheLogModeAndFiveNuls) {
    const VrpnCookie c = make_vrpn_cookie();
    const std::string expected("vrpn: ver. 07.38  0\0\0\0\0\0", 24);
    EXPECT_EQ(std::string(c.begin(), c.end()), expected);
    EXPECT_EQ(check_vrpn_cookie(c), VrpnCookieCheck::exact);
}

TEST(VrpnCookie, TheMajorVersionMustMatchAndTheMinorMayDiffer) {
    EXPECT_EQ(check_vrpn_cookie(cookie_bytes("07.38")), VrpnCookieCheck::exact);
    EXPECT_EQ(check_vrpn_cookie(cookie_bytes("07.35")), VrpnCookieCheck::other_minor);
    EXPECT_EQ(check_vrpn_cookie(cookie_bytes("07.00")), VrpnCookieCheck::other_minor);
    EXPECT_EQ(check_vrpn_cookie(cookie_bytes("08.00")), VrpnCookieCheck::refused);
    EXPECT_EQ(check_vrpn_cookie(cookie_bytes("06.99")), VrpnCookieCheck::refused);
    EXPECT_EQ(check_vrpn_cookie(Bytes(24, 0)), VrpnCookieCheck::refused);
    const Bytes whole = cookie_bytes("07.38");
    EXPECT_EQ(check_vrpn_cookie(Bytes(whole.begin(), whole.begin() + 20)), VrpnCookieCheck::refused);  // cut short
    EXPECT_EQ(vrpn_cookie_text(cookie_bytes("08.00")), "vrpn: ver. 08.00  0");
}

TEST(VrpnFraming, APosQuatMessageIsAHeaderAndSixtyFourBytes) {
    // 1700000000.250000 s, sender 3, type 5: sensor 1 at (1, -2, 0.5), quaternion (x y z w)
    // = (0, 0, 0.6, 0.8). Length 24 + 64 = 88, a multiple of 8: no padding.
    const Bytes m = message(1'700'000'000, 250'000, 3, 5, pos_quat(1, 1.0, -2.0, 0.5, 0, 0, 0.6, 0.8));
    ASSERT_EQ(m.size(), 88u);
    EXPECT_EQ(Bytes(m.begin(), m.begin() + 12), (Bytes{0, 0, 0, 0x58, 0x65, 0x53, 0xF1, 0x00, 0x00, 0x03, 0xD0, 0x90}));
    // pos x = 1.0 is 3FF0 0000 0000 0000 at payload offset 8.
    EXPECT_EQ(Bytes(m.begin() + 32, m.begin() + 40), (Bytes{0x3F, 0xF0, 0, 0, 0, 0, 0, 0}));

    VrpnStreamFramer f(false);
    f.feed(m);
    const auto got = f.next();
    ASSERT_TRUE(got);
    EXPECT_EQ(got->header.length, 88u);
    EXPECT_EQ(got->header.sender, 3);
    EXPECT_EQ(got->header.type, 5);
    EXPECT_EQ(got->header.sequence, 9u);
    EXPECT_EQ(vrpn_time_ns(got->header), 1'700'000'000'250'000'000);
    ASSERT_EQ(got->payload.size(), 64u);
    const auto p = decode_vrpn_pos_quat(got->payload);
    ASSERT_TRUE(p);
    EXPECT_EQ(p->sensor, 1);
    EXPECT_EQ(p->position, glm::dvec3(1.0, -2.0, 0.5));
    EXPECT_EQ(p->orientation.x, 0.0);
    EXPECT_EQ(p->orientation.z, 0.6);
    EXPECT_EQ(p->orientation.w, 0.8);
    EXPECT_FALSE(f.next());
    EXPECT_EQ(f.buffered(), 0u);
}

TEST(VrpnFraming, PaddingToEightIsNotInTheLengthAndIsSkipped) {
    // "Tracker0": payload 4 + 9 = 13 bytes, length 37, 40 bytes on the wire with 3 of padding.
    const Bytes sender = message(10, 0, 0, kVrpnSenderDescription, name_payload("Tracker0"));
    ASSERT_EQ(sender.size(), 40u);
    EXPECT_EQ(sender[3], 37);
    const Bytes type = message(10, 0, 1, kVrpnTypeDescription, name_payload("vrpn_Tracker Pos_Quat"));
    VrpnStreamFramer f(false);
    f.feed(cat({sender, type}));
    auto a = f.next();
    auto b = f.next();
    ASSERT_TRUE(a && b);
    EXPECT_EQ(a->payload.size(), 13u);
    EXPECT_EQ(decode_vrpn_name(a->payload), "Tracker0");
    EXPECT_EQ(a->header.type, -1);
    EXPECT_EQ(b->header.sender, 1);
    EXPECT_EQ(b->header.type, -2);
    EXPECT_EQ(decode_vrpn_name(b->payload), "vrpn_Tracker Pos_Quat");
}

TEST(VrpnFraming, OurDescriptionsAreTheBytesVrpnSends) {
    Bytes expected = message(10, 0, 7, -2, name_payload("vrpn_Tracker Pos_Quat"), 0);  // our padding is zeros
    expected[23] = 0;  // and our sequence number 0
    EXPECT_EQ(encode_vrpn_name_description(kVrpnTypeDescription, 7, "vrpn_Tracker Pos_Quat", 10, 0), expected);
}

TEST(VrpnFraming, UdpDescriptionHasThePortAsSenderAndTheAddressAsText) {
    const Bytes m = encode_vrpn_udp_description(50123, "127.0.0.1", 1, 2);
    Bytes expected;
    be32(expected, 24 + 10);
    be32(expected, 1);
    be32(expected, 2);
    be32(expected, 50123);  // 0x0000C3CB
    be32(expected, 0xFFFFFFFD);  // -3
    be32(expected, 0);
    text(expected, "127.0.0.1");
    expected.insert(expected.end(), {0, 0, 0, 0, 0, 0, 0});  // the NUL, then padding to 40
    EXPECT_EQ(m, expected);
    EXPECT_EQ(decode_vrpn_udp_description(Bytes(m.begin() + 24, m.begin() + 34)), "127.0.0.1");
}

TEST(VrpnFraming, TheLobIsTheAddressAPortAndANul) {
    const Bytes lob = encode_vrpn_lob("127.0.0.1", 60729);
    EXPECT_EQ(std::string(lob.begin(), lob.end()), std::string("127.0.0.1 60729\0", 16));
}

TEST(VrpnFraming, AMessageSplitAcrossTcpReadsComesWholeAtEverySplit) {
    const Bytes stream = cat({cookie_bytes("07.38"), message(1, 0, 0, -1, name_payload("Tracker0")),
                              message(2, 500, 0, 4, pos_quat(0, 1, 2, 3, 0, 0, 0, 1))});
    for (std::size_t cut = 0; cut <= stream.size(); ++cut) {
        VrpnStreamFramer f;
        std::vector<VrpnMessage> got;
        f.feed({stream.data(), cut});
        while (auto m = f.next()) got.push_back(*m);
        f.feed({stream.data() + cut, stream.size() - cut});
        while (auto m = f.next()) got.push_back(*m);
        ASSERT_TRUE(f.cookie()) << cut;
        EXPECT_EQ(check_vrpn_cookie(*f.cookie()), VrpnCookieCheck::exact);
        ASSERT_EQ(got.size(), 2u) << cut;
        EXPECT_EQ(decode_vrpn_name(got[0].payload), "Tracker0");
        EXPECT_EQ(got[1].header.tv_usec, 500);
        EXPECT_EQ(decode_vrpn_pos_quat(got[1].payload)->position.z, 3.0);
    }
    // One byte at a time.
    VrpnStreamFramer f;
    int n = 0;
    for (std::uint8_t byte : stream) {
        f.feed({&byte, 1});
        while (f.next()) ++n;
    }
    EXPECT_EQ(n, 2);
}

TEST(VrpnFraming, ALengthThatCannotBeFramedFailsTheStream) {
    for (std::uint32_t bad : {0u, 23u, (1u << 20) + 1, 0xFFFFFFFFu}) {
        Bytes m = message(1, 0, 0, 4, {});
        m[0] = static_cast<std::uint8_t>(bad >> 24);
        m[1] = static_cast<std::uint8_t>(bad >> 16);
        m[2] = static_cast<std::uint8_t>(bad >> 8);
        m[3] = static_cast<std::uint8_t>(bad);
        VrpnStreamFramer f(false);
        f.feed(m);
        EXPECT_FALSE(f.next());
        EXPECT_TRUE(f.failed()) << bad;
        EXPECT_EQ(f.bad_length(), bad);
    }
    // A header-only message (length 24) is fine: ping and pong are empty.
    VrpnStreamFramer f(false);
    f.feed(message(1, 0, 0, 4, {}));
    EXPECT_TRUE(f.next());
    EXPECT_FALSE(f.failed());
}

TEST(VrpnDatagram, OneDatagramCarriesSeveralMessages) {
    const Bytes d = cat({message(5, 1, 0, 4, pos_quat(0, 1, 0, 0, 0, 0, 0, 1)),
                         message(5, 1, 0, 4, pos_quat(1, 2, 0, 0, 0, 0, 0, 1)), message(5, 2, 0, 6, {1, 2, 3})});
    const VrpnDatagram got = split_vrpn_datagram(d);
    EXPECT_FALSE(got.malformed);
    ASSERT_EQ(got.messages.size(), 3u);
    EXPECT_EQ(decode_vrpn_pos_quat(got.messages[1].payload)->sensor, 1);
    EXPECT_EQ(got.messages[2].payload, (Bytes{1, 2, 3}));
    // The last message's padding may be missing; a message running past the end is not.
    const Bytes unpadded(d.begin(), d.end() - 5);
    EXPECT_FALSE(split_vrpn_datagram(unpadded).malformed);
    const Bytes cut(d.begin(), d.end() - 6);
    const VrpnDatagram c = split_vrpn_datagram(cut);
    EXPECT_TRUE(c.malformed);
    EXPECT_EQ(c.messages.size(), 2u);
    EXPECT_TRUE(split_vrpn_datagram(Bytes(10, 0)).malformed);
}

TEST(VrpnPayloads, VelocityCarriesItsRotationAndDt) {
    // vrpn_Tracker_Spin at 0.25 rev/s about z: dt = 0.9 * 0.5 / 0.25 = 1.8 s, and the
    // quaternion turns 1.8 * 0.25 * 2 pi = 0.9 pi in it: pi / 2 rad/s.
    const double half = 0.45 * std::numbers::pi;
    Bytes p;
    be32(p, 0);
    be32(p, 0);
    for (double v : {0.5, 0.0, -1.0, 0.0, 0.0, std::sin(half), std::cos(half), 1.8}) bef64(p, v);
    const auto r = decode_vrpn_tracker_rate(p);
    ASSERT_TRUE(r);
    EXPECT_EQ(r->linear, glm::dvec3(0.5, 0.0, -1.0));
    EXPECT_EQ(r->dt_s, 1.8);
    const auto w = vrpn_angular_velocity(*r, glm::dquat(1, 0, 0, 0));
    ASSERT_TRUE(w);
    EXPECT_NEAR(w->x, 0, 1e-12);
    EXPECT_NEAR(w->y, 0, 1e-12);
    EXPECT_NEAR(w->z, std::numbers::pi / 2, 1e-12);
    // A body turned 90 degrees about x sees the tracker's z axis as its own y (R^T z = y).
    const double c = std::sqrt(0.5);
    const auto wb = vrpn_angular_velocity(*r, glm::dquat(c, c, 0, 0));
    ASSERT_TRUE(wb);
    EXPECT_NEAR(wb->x, 0, 1e-12);
    EXPECT_NEAR(wb->y, std::numbers::pi / 2, 1e-12);
    EXPECT_NEAR(wb->z, 0, 1e-12);
    // No rate without a positive dt or a unit quaternion.
    VrpnTrackerRate bad = *r;
    bad.dt_s = 0;
    EXPECT_FALSE(vrpn_angular_velocity(bad, glm::dquat(1, 0, 0, 0)));
    bad = *r;
    bad.rotation = glm::dquat(2, 0, 0, 0);
    EXPECT_FALSE(vrpn_angular_velocity(bad, glm::dquat(1, 0, 0, 0)));
    bad = *r;
    bad.dt_s = 1e-320;  // pi / 2 over it is beyond a double
    EXPECT_FALSE(vrpn_angular_velocity(bad, glm::dquat(1, 0, 0, 0)));
}

TEST(VrpnPayloads, QuaternionsOfAnySizeAreMadeUnits) {
    const auto big = unit_quaternion(glm::dquat(0.8e200, 0, 0, 0.6e200));  // its length would overflow
    ASSERT_TRUE(big);
    EXPECT_NEAR(big->w, 0.8, 1e-15);
    EXPECT_NEAR(big->z, 0.6, 1e-15);
    const auto tiny = unit_quaternion(glm::dquat(0, 1e-300, 0, 0));  // and this one underflow
    ASSERT_TRUE(tiny);
    EXPECT_EQ(tiny->x, 1.0);
    EXPECT_FALSE(unit_quaternion(glm::dquat(0, 0, 0, 0)));
}

TEST(VrpnPayloads, ButtonsAndAnalogs) {
    Bytes change;
    be32(change, 2);
    be32(change, 1);
    const auto c = decode_vrpn_button_change(change);
    ASSERT_TRUE(c);
    EXPECT_EQ(c->button, 2);
    EXPECT_EQ(c->state, 1);

    Bytes states;
    be32(states, 3);
    for (std::uint32_t s : {0u, 1u, 0u}) be32(states, s);
    EXPECT_EQ(decode_vrpn_button_states(states), (std::vector<std::int32_t>{0, 1, 0}));

    Bytes analog;
    for (double v : {3.0, 0.25, -1.0, 0.0}) bef64(analog, v);  // a float64 count, then the channels
    EXPECT_EQ(decode_vrpn_analog_channel(analog), (std::vector<double>{0.25, -1.0, 0.0}));
}

TEST(VrpnPayloads, MalformedPayloadsAreRefused) {
    const Bytes good = pos_quat(0, 1, 2, 3, 0, 0, 0, 1);
    EXPECT_FALSE(decode_vrpn_pos_quat(Bytes(good.begin(), good.end() - 1)));
    EXPECT_FALSE(decode_vrpn_pos_quat(cat({good, Bytes{0}})));
    EXPECT_FALSE(decode_vrpn_pos_quat(pos_quat(-1, 1, 2, 3, 0, 0, 0, 1)));
    EXPECT_FALSE(decode_vrpn_pos_quat(pos_quat(0, std::nan(""), 2, 3, 0, 0, 0, 1)));
    EXPECT_FALSE(decode_vrpn_pos_quat(pos_quat(0, 1, 2, 3, 0, 0, 0, std::numeric_limits<double>::infinity())));
    EXPECT_FALSE(decode_vrpn_tracker_rate(good));  // 64 bytes, not 72
    EXPECT_FALSE(decode_vrpn_button_change(Bytes(7, 0)));

    Bytes states;
    be32(states, 3);
    be32(states, 1);
    EXPECT_FALSE(decode_vrpn_button_states(states));  // 3 said, 1 given
    Bytes negative;
    be32(negative, 0xFFFFFFFF);
    EXPECT_FALSE(decode_vrpn_button_states(negative));

    for (double count : {2.5, -1.0, 3.0, 1e300, std::nan("")}) {
        Bytes a;
        for (double v : {count, 1.0, 2.0}) bef64(a, v);
        EXPECT_FALSE(decode_vrpn_analog_channel(a)) << count;
    }
    Bytes inf;
    for (double v : {1.0, std::numeric_limits<double>::infinity()}) bef64(inf, v);
    EXPECT_FALSE(decode_vrpn_analog_channel(inf));

    Bytes no_nul;
    be32(no_nul, 4);
    text(no_nul, "abcd");
    EXPECT_FALSE(decode_vrpn_name(no_nul));
    Bytes inner_nul;
    be32(inner_nul, 4);
    text(inner_nul, std::string_view("a\0c\0", 4));
    EXPECT_FALSE(decode_vrpn_name(inner_nul));
    EXPECT_FALSE(decode_vrpn_name(name_payload(std::string(100, 'x'))));  // 101 with its NUL
    EXPECT_TRUE(decode_vrpn_name(name_payload(std::string(99, 'x'))));
    Bytes longer;
    be32(longer, 50);
    text(longer, "short");
    longer.push_back(0);
    EXPECT_FALSE(decode_vrpn_name(longer));  // says 50 bytes, holds 6
    EXPECT_FALSE(decode_vrpn_udp_description(Bytes{'1', '2'}));
}

// The reader of one connection, fed what a server sends: its descriptions, then reports.
struct ReaderRun {
    VrpnDeviceReader reader{"Tracker0"};
    std::vector<NetEvent> events;
    NetStats stats;
    void feed(const Bytes& m, Time arrival = 1'000'000'000) {
        VrpnStreamFramer f(false);
        f.feed(m);
        while (auto msg = f.next()) reader.read(*msg, arrival, events, stats);
        ASSERT_FALSE(f.failed());
    }
    void describe() {
        feed(cat({message(1, 0, 0, -1, name_payload("Tracker0")), message(1, 0, 1, -1, name_payload("Spin0")),
                  message(1, 0, 4, -2, name_payload("vrpn_Tracker Pos_Quat")),
                  message(1, 0, 5, -2, name_payload("vrpn_Tracker Velocity")),
                  message(1, 0, 6, -2, name_payload("vrpn_Button Change")),
                  message(1, 0, 7, -2, name_payload("vrpn_Button States")),
                  message(1, 0, 8, -2, name_payload("vrpn_Analog Channel")),
                  message(1, 0, 9, -2, name_payload("vrpn_Base ping_message"))}));
    }
};

TEST(VrpnDeviceReader, HandsOnItsOwnDevicesReportsOnly) {
    ReaderRun r;
    r.describe();
    EXPECT_EQ(r.stats.messages, 8u);
    r.feed(message(100, 0, 0, 4, pos_quat(1, 1, 2, 3, 0, 0, 0, 2)), 5'000'000'000);  // ours; |q| = 2
    r.feed(message(100, 0, 1, 4, pos_quat(0, 9, 9, 9, 0, 0, 0, 1)));  // Spin0's: not ours
    ASSERT_EQ(r.events.size(), 1u);
    const NetEvent& e = r.events[0];
    EXPECT_EQ(e.kind, NetEvent::Kind::pose);
    EXPECT_EQ(e.sensor, 1);
    EXPECT_EQ(e.pose.position, glm::dvec3(1, 2, 3));
    EXPECT_EQ(e.pose.orientation.w, 1.0);  // made a unit
    EXPECT_FALSE(e.pose.linear_velocity);
    EXPECT_EQ(e.arrival, 5'000'000'000);
    EXPECT_EQ(e.time, 5'000'000'000);  // the first report: its arrival
    EXPECT_EQ(r.stats.sensors, std::vector<int>{1});
    EXPECT_EQ(r.stats.malformed + r.stats.unknown, 0u);
}

TEST(VrpnDeviceReader, VelocityGoesWithTheLastPoseOfItsSensor) {
    ReaderRun r;
    r.describe();
    Bytes vel;
    be32(vel, 1);
    be32(vel, 1);
    for (double v : {0.5, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.1}) bef64(vel, v);
    r.feed(message(100, 0, 0, 5, vel));  // no pose for sensor 1 yet: nothing
    EXPECT_TRUE(r.events.empty());
    r.feed(cat({message(100, 0, 0, 4, pos_quat(1, 1, 2, 3, 0, 0, 0, 1)), message(100, 0, 0, 5, vel)}));
    ASSERT_EQ(r.events.size(), 2u);
    EXPECT_EQ(r.events[1].pose.position, glm::dvec3(1, 2, 3));
    EXPECT_EQ(r.events[1].pose.linear_velocity, glm::dvec3(0.5, 0, 0));
    EXPECT_EQ(r.events[1].pose.angular_velocity, glm::dvec3(0, 0, 0));
    EXPECT_GT(r.events[1].time, r.events[0].time);
}

TEST(VrpnDeviceReader, ButtonStatesAreTheChangesTheyAmountTo) {
    ReaderRun r;
    r.describe();
    const auto states = [](std::initializer_list<std::uint32_t> s) {
        Bytes b;
        be32(b, static_cast<std::uint32_t>(s.size()));
        for (std::uint32_t v : s) be32(b, v);
        return b;
    };
    r.feed(message(100, 0, 0, 7, states({0, 1, 0})));  // the first: all three
    ASSERT_EQ(r.events.size(), 3u);
    EXPECT_TRUE(r.events[1].pressed);
    EXPECT_FALSE(r.events[2].pressed);
    Bytes change;
    be32(change, 2);
    be32(change, 1);
    r.feed(message(101, 0, 0, 6, change));
    ASSERT_EQ(r.events.size(), 4u);
    EXPECT_EQ(r.events[3].kind, NetEvent::Kind::button);
    EXPECT_EQ(r.events[3].index, 2);
    EXPECT_TRUE(r.events[3].pressed);
    r.feed(message(102, 0, 0, 7, states({1, 1, 1})));  // only button 0 changed
    ASSERT_EQ(r.events.size(), 5u);
    EXPECT_EQ(r.events[4].index, 0);
    EXPECT_TRUE(r.events[4].pressed);
}

TEST(VrpnDeviceReader, AnalogChannelsComeAsOneEvent) {
    ReaderRun r;
    r.describe();
    Bytes a;
    for (double v : {2.0, 0.5, -0.5}) bef64(a, v);
    r.feed(message(100, 0, 0, 8, a));
    ASSERT_EQ(r.events.size(), 1u);
    EXPECT_EQ(r.events[0].kind, NetEvent::Kind::analog);
    EXPECT_EQ(r.events[0].values, (std::vector<double>{0.5, -0.5}));
}

TEST(VrpnDeviceReader, WhatItCannotReadIsCountedAndSkipped) {
    ReaderRun r;
    r.describe();
    r.feed(message(100, 0, 0, 4, Bytes(63, 0)));  // short Pos_Quat: malformed
    r.feed(message(100, 0, 0, 4, pos_quat(0, 0, 0, 0, 0, 0, 0, 0)));  // zero quaternion: malformed
    Bytes no_nul;
    be32(no_nul, 3);
    text(no_nul, "abc");
    r.feed(message(100, 0, 2, -1, no_nul));  // sender name without NUL: malformed
    r.feed(message(100, 0, 0, 9, {}));  // a ping: unknown to us
    r.feed(message(100, 0, 0, 77, {}));  // a type never described: unknown
    r.feed(message(100, 0, 42, 4, pos_quat(0, 0, 0, 0, 0, 0, 0, 1)));  // a sender never described
    r.feed(message(100, 0, 0, -9, {}));  // a system type VRPN does not have
    EXPECT_TRUE(r.events.empty());
    EXPECT_EQ(r.stats.malformed, 3u);
    EXPECT_EQ(r.stats.unknown, 4u);
    EXPECT_EQ(r.stats.messages, 8u + 7u);
}

TEST(VrpnAddress, TheDefaultModeWithPortAndSensor) {
    auto a = parse_vrpn_address("Tracker0@localhost");
    ASSERT_TRUE(a) << a.error().message;
    EXPECT_EQ(a->device, "Tracker0");
    EXPECT_EQ(a->host, "localhost");
    EXPECT_EQ(a->port, 3883);
    EXPECT_FALSE(a->tcp_only);
    EXPECT_FALSE(a->sensor_given);
    EXPECT_EQ(a->sensor, 0);

    a = parse_vrpn_address("Spin0@192.168.1.5:3900#1");
    ASSERT_TRUE(a) << a.error().message;
    EXPECT_EQ(a->device, "Spin0");
    EXPECT_EQ(a->host, "192.168.1.5");
    EXPECT_EQ(a->port, 3900);
    EXPECT_TRUE(a->sensor_given);
    EXPECT_EQ(a->sensor, 1);
}

TEST(VrpnAddress, TheTcpForm) {
    auto a = parse_vrpn_address("Tracker0@tcp://localhost:3883#2");
    ASSERT_TRUE(a) << a.error().message;
    EXPECT_TRUE(a->tcp_only);
    EXPECT_EQ(a->host, "localhost");
    EXPECT_EQ(a->port, 3883);
    EXPECT_EQ(a->sensor, 2);
    a = parse_vrpn_address("Tracker0@tcp://10.0.0.2");  // VRPN's default port
    ASSERT_TRUE(a) << a.error().message;
    EXPECT_TRUE(a->tcp_only);
    EXPECT_EQ(a->port, 3883);
}

TEST(VrpnAddress, ErrorsSayWhatIsWrongAndTheForms) {
    for (const char* bad : {"Tracker0", "@localhost", "Tracker0@", "Tracker0@host:0", "Tracker0@host:65536",
                            "Tracker0@host:x", "Tracker0@host#", "Tracker0@host#-1", "Tracker0@host#a",
                            "Tracker0@udp://host", "Tracker0@tcp://", "Tracker0@tcp://:3883", "Tracker0@a/b"}) {
        auto a = parse_vrpn_address(bad);
        ASSERT_FALSE(a) << bad;
        EXPECT_NE(a.error().message.find("NAME@HOST[:PORT][#SENSOR]"), std::string::npos) << bad;
        EXPECT_NE(a.error().message.find(bad), std::string::npos) << bad;
    }
    EXPECT_NE(parse_vrpn_address("Tracker0").error().message.find("no '@'"), std::string::npos);
    EXPECT_NE(parse_vrpn_address("Tracker0@host:99999").error().message.find("port"), std::string::npos);
    EXPECT_NE(parse_vrpn_address("Tracker0@host#x").error().message.find("sensor"), std::string::npos);
}

}  // namespace
}  // namespace vergence::devices::net
