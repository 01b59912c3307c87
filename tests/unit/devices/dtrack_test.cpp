// ART DTrack2's UDP ASCII output (devices/net/dtrack.h): the example lines of ART's manual
// parsed into the values written in them, rotations worked out by hand, untracked targets,
// flystick buttons and controllers, malformed lines counted and skipped while the rest of the
// datagram counts, the address form, and the receiver over loopback with a plain UDP socket.
#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <condition_variable>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "base/clock.h"
#include "devices/net/dtrack.h"

namespace vergence::devices::net {
namespace {

const double kS45 = std::sqrt(0.5);  // sin 45 degrees = cos 45 degrees

// Example lines of the "System user manual ARTtrack, TRACKPACK & DTrack2" (A.R.T. GmbH),
// Technical Appendix B.2 "Output of Measurement Data via Ethernet": B.2.1 (fr), B.2.2 (ts),
// B.2.3 (6d), B.2.4 (6di), B.2.6 (6df, the older flystick format), B.2.7 (6dmt2). The manual
// breaks the long ones over several lines; DTrack sends each as one.
const std::string kManualFr = "fr 21753";
const std::string kManualTs = "ts 39596.024831";
const std::string kManual6d =
    "6d 1 [0 1.000][326.848 -187.216 109.503 -160.4704 -3.6963 -7.0913][-0.940508 -0.339238 -0.019025 0.333599 "
    "-0.932599 0.137735 -0.064467 0.123194 0.990286]";
const std::string kManual6di =
    "6di 2 [0 1 2.135][326.848 -187.216 109.503][-0.940508 -0.339238 -0.019025 0.333599 -0.932599 0.137735 -0.064467 "
    "0.123194 0.990286] [1 0 0.000][0.000 0.000 0.000][0.000000 0.000000 0.000000 0.000000 0.000000 0.000000 "
    "0.000000 0.000000 0.000000]";
const std::string kManual6df =
    "6df 1 [0 1.000 2][261.103 116.520 41.085 19.6522 -57.3530 116.5992][-0.241543 0.968868 -0.054332 -0.482366 "
    "-0.168461 -0.859619 -0.842010 -0.181427 0.508039]";
const std::string kManual6dmt2 =
    "6dmt2 1 1 [0 1.000 4 2.000][326.848 -187.216 109.503][0.911812 -0.038421 0.408806 0.095040 0.988324 -0.119094 "
    "-0.399457 0.147444 0.904817][0][8.178e-04 9.166e-04 1.084e-03 4.463e-02 9.025e-03 1.286e-02]";

std::string crlf(const std::vector<std::string>& lines) {
    std::string s;
    for (const auto& l : lines) s += l + "\r\n";
    return s;
}

TEST(DtrackParse, TheManualsExampleLinesGiveTheValuesWrittenInThem) {
    const DtrackFrame f =
        parse_dtrack(crlf({kManualFr, kManualTs, "6dcal 3", kManual6d, kManual6di, kManual6df, kManual6dmt2}));
    ASSERT_TRUE(f.frame.has_value());
    EXPECT_EQ(*f.frame, 21753u);
    ASSERT_TRUE(f.timestamp_s.has_value());
    EXPECT_DOUBLE_EQ(*f.timestamp_s, 39596.024831);
    ASSERT_TRUE(f.calibrated_bodies.has_value());
    EXPECT_EQ(*f.calibrated_bodies, 3);
    ASSERT_EQ(f.bodies.size(), 1u);
    const DtrackBody& b = f.bodies[0];
    EXPECT_EQ(b.id, 0);
    EXPECT_DOUBLE_EQ(b.quality, 1.0);
    EXPECT_DOUBLE_EQ(b.position_mm.x, 326.848);
    EXPECT_DOUBLE_EQ(b.position_mm.y, -187.216);
    EXPECT_DOUBLE_EQ(b.position_mm.z, 109.503);
    // b0 b1 b2 the first column (R = [b0 b3 b6; b1 b4 b7; b2 b5 b8], manual B.2.3); glm m[col][row].
    EXPECT_DOUBLE_EQ(b.rotation[0][0], -0.940508);
    EXPECT_DOUBLE_EQ(b.rotation[0][1], -0.339238);
    EXPECT_DOUBLE_EQ(b.rotation[0][2], -0.019025);
    EXPECT_DOUBLE_EQ(b.rotation[1][0], 0.333599);
    EXPECT_DOUBLE_EQ(b.rotation[2][1], 0.123194);
    EXPECT_DOUBLE_EQ(b.rotation[2][2], 0.990286);
    EXPECT_TRUE(f.flysticks.empty());
    EXPECT_EQ(f.lines, 7);
    EXPECT_EQ(f.skipped_lines, 3);  // 6di, 6df, 6dmt2
    EXPECT_EQ(f.malformed_lines, 0);
}

TEST(DtrackParse, ABareLineFeedOrCarriageReturnEndsALineAsCrLfDoes) {
    const std::string lf = kManualFr + "\n" + kManual6d + "\n";
    const std::string cr = kManualFr + "\r" + kManual6d;
    for (const std::string& text : {lf, cr}) {
        const DtrackFrame f = parse_dtrack(text);
        EXPECT_EQ(f.frame.value_or(0), 21753u);
        ASSERT_EQ(f.bodies.size(), 1u);
        EXPECT_DOUBLE_EQ(f.bodies[0].position_mm.x, 326.848);
        EXPECT_EQ(f.lines, 2);
        EXPECT_EQ(f.malformed_lines, 0);
    }
}

// b0 ... b8 column by column for rotations worked out by hand, and their quaternions.
struct HandRotation {
    const char* what;
    std::string b;
    glm::dquat q;  // w, x, y, z
};

TEST(DtrackRotation, MatricesBecomeTheQuaternionsWorkedOutByHand) {
    const double h = 0.5;
    const std::vector<HandRotation> cases = {
        // x -> y, y -> -x: columns (0 1 0), (-1 0 0), (0 0 1); q = (cos 45, 0, 0, sin 45).
        {"90 about z", "0 1 0 -1 0 0 0 0 1", {kS45, 0, 0, kS45}},
        // y -> z, z -> -y: columns (1 0 0), (0 0 1), (0 -1 0).
        {"90 about x", "1 0 0 0 0 1 0 -1 0", {kS45, kS45, 0, 0}},
        // z -> x, x -> -z: columns (0 0 -1), (0 1 0), (1 0 0).
        {"90 about y", "0 0 -1 0 1 0 1 0 0", {kS45, 0, kS45, 0}},
        // Trace -1: w = 0, where taking w from the trace alone would divide by zero.
        {"180 about x", "1 0 0 0 -1 0 0 0 -1", {0, 1, 0, 0}},
        {"180 about y", "-1 0 0 0 1 0 0 0 -1", {0, 0, 1, 0}},
        {"180 about z", "-1 0 0 0 -1 0 0 0 1", {0, 0, 0, 1}},
        // 120 about (1 1 1)/sqrt 3: x -> y -> z -> x; q = (cos 60, sin 60 / sqrt 3 (1 1 1)).
        {"120 about (1 1 1)", "0 1 0 0 0 1 1 0 0", {h, h, h, h}},
        {"identity", "1 0 0 0 1 0 0 0 1", {1, 0, 0, 0}},
    };
    for (const auto& c : cases) {
        const DtrackFrame f = parse_dtrack("6d 1 [4 1.000][1000 -2000 500 0 0 0][" + c.b + "]\r\n");
        ASSERT_EQ(f.bodies.size(), 1u) << c.what;
        const glm::dquat q = rotation_quaternion(f.bodies[0].rotation);
        EXPECT_NEAR(q.w, c.q.w, 1e-12) << c.what;
        EXPECT_NEAR(q.x, c.q.x, 1e-12) << c.what;
        EXPECT_NEAR(q.y, c.q.y, 1e-12) << c.what;
        EXPECT_NEAR(q.z, c.q.z, 1e-12) << c.what;
    }
}

TEST(DtrackRotation, TheManualsMatrixAndItsQuaternionTurnVectorsAlike) {
    const DtrackFrame f = parse_dtrack(kManual6d);
    ASSERT_EQ(f.bodies.size(), 1u);
    const glm::dmat3& r = f.bodies[0].rotation;
    const glm::dquat q = rotation_quaternion(r);
    EXPECT_NEAR(q.w * q.w + q.x * q.x + q.y * q.y + q.z * q.z, 1.0, 1e-12);
    for (const glm::dvec3 v : {glm::dvec3(1, 0, 0), glm::dvec3(0, 1, 0), glm::dvec3(0.3, -0.5, 2)}) {
        const glm::dvec3 a = r * v, b = q * v;
        EXPECT_NEAR(a.x, b.x, 1e-5);
        EXPECT_NEAR(a.y, b.y, 1e-5);
        EXPECT_NEAR(a.z, b.z, 1e-5);
    }
}

TEST(DtrackParse, AnUntrackedBodyIsKeptWithItsQualityBelowZero) {
    // DTrack sends quality -1 and zeros (even a zero matrix) for a target it does not see.
    const DtrackFrame f = parse_dtrack(
        "6d 2 [2 -1.000][0 0 0 0 0 0][0 0 0 0 0 0 0 0 0][5 1.000][1 2 3 0 0 0]"
        "[1 0 0 0 1 0 0 0 1]\r\n");
    EXPECT_EQ(f.malformed_lines, 0);
    ASSERT_EQ(f.bodies.size(), 2u);
    EXPECT_EQ(f.bodies[0].id, 2);
    EXPECT_LT(f.bodies[0].quality, 0);
    EXPECT_EQ(f.bodies[1].id, 5);
    EXPECT_DOUBLE_EQ(f.bodies[1].position_mm.z, 3.0);
}

TEST(DtrackParse, FlystickButtonsAreBitWordsOf32AndControllersFollowThem) {
    // Layout of manual B.2.5 and DTrackParser::parseLine_6df2: [id qu nbt nct][sx sy sz]
    // [b0 ... b8][bt0 ... ct0 ...]. Flystick 0: 6 buttons in one word, 5 = buttons 0 and 2;
    // flystick 1, untracked with a zero matrix: 40 buttons in two words, 2 in the second =
    // button 33.
    const DtrackFrame f = parse_dtrack(
        "6df2 2 2 [0 1.000 6 2][-48.603 -122.146 -389.220][0 1 0 -1 0 0 0 0 1][5 0.50 -1.00]"
        "[1 -1.000 40 3][0.000 0.000 0.000][0 0 0 0 0 0 0 0 0][0 2 0.00 0.25 1.00]\r\n");
    EXPECT_EQ(f.malformed_lines, 0);
    ASSERT_EQ(f.flysticks.size(), 2u);
    const DtrackFlystick& a = f.flysticks[0];
    EXPECT_EQ(a.id, 0);
    EXPECT_DOUBLE_EQ(a.position_mm.z, -389.220);
    EXPECT_EQ(a.buttons, (std::vector<bool>{true, false, true, false, false, false}));
    EXPECT_EQ(a.controllers, (std::vector<double>{0.5, -1.0}));
    const DtrackFlystick& b = f.flysticks[1];
    EXPECT_EQ(b.id, 1);
    EXPECT_LT(b.quality, 0);
    ASSERT_EQ(b.buttons.size(), 40u);
    for (std::size_t i = 0; i < 40; ++i) EXPECT_EQ(b.buttons[i], i == 33) << i;
    EXPECT_EQ(b.controllers, (std::vector<double>{0.0, 0.25, 1.0}));
}

TEST(DtrackParse, MarkersAreCounted) {
    const DtrackFrame f = parse_dtrack("3d 3 [12 1.000][1.1 2.2 3.3][13 1.000][4 5 6][14 1.000][7 8 9]\r\n3d 0\r\n");
    EXPECT_EQ(f.markers, 3);
    EXPECT_EQ(f.malformed_lines, 0);
}

TEST(DtrackParse, MalformedLinesAreCountedAndSkippedWhileTheRestOfTheDatagramCounts) {
    const std::string pose = "[1 2 3 0 0 0][1 0 0 0 1 0 0 0 1]";
    const std::vector<std::string> bad = {
        "6d 1 [0 1.000][1 2 3 0 0 0][1 0 0 0 1 0 0 0 1",  // a missing bracket
        "6d 1 [0 1.000 [1 2 3 0 0 0][1 0 0 0 1 0 0 0 1]",  // another
        "6d 1 [0 1.000][1 2 3 0 0][1 0 0 0 1 0 0 0 1]",  // a missing field
        "6d 1 [0 1.000][1 2 3 0 0 0 7][1 0 0 0 1 0 0 0 1]",  // an extra one
        "6d 2 [0 1.000]" + pose,  // a count above the blocks
        "6d 0 [0 1.000]" + pose,  // and below
        "6d 1 [0 1.000][1 2 x 0 0 0][1 0 0 0 1 0 0 0 1]",  // not a number
        "6d 1 [0 1.000][1 2 3.5.1 0 0 0][1 0 0 0 1 0 0 0 1]",
        "6d 1 [0 1.000][1 2 nan 0 0 0][1 0 0 0 1 0 0 0 1]",  // NaN
        "6d 1 [0 1.000][1 2 inf 0 0 0][1 0 0 0 1 0 0 0 1]",  // infinite
        "6d 1 [0 1.000][1 2 1e999 0 0 0][1 0 0 0 1 0 0 0 1]",  // too large for a double
        "6d 1 [0 1.000][1 2 3 0 0 0][2 0 0 0 2 0 0 0 2]",  // tracked, but not a rotation
        "6d 1 [0 1.000][1 2 3 0 0 0][-1 0 0 0 -1 0 0 0 -1]",  // a reflection
        "6d 2 [0 1.000]" + pose + "[0 1.000]" + pose,  // one id twice
        "6d 999999999 [0 1.000]" + pose,  // an absurd count
        "6d 1 [-1 1.000]" + pose,  // a negative id
        "6d",
        "6df2 1 1 [0 1.000 100000 2][1 2 3][1 0 0 0 1 0 0 0 1][0 0 0]",  // absurd buttons
        "6df2 1 1 [0 1.000 6 2][1 2 3][1 0 0 0 1 0 0 0 1][0 0]",  // a controller missing
        "6df2 1 1 [0 1.000 6 2][1 2 3][1 0 0 0 1 0 0 0 1][0 0 0 0]",  // one too many
        "6df2 1 1 [0 1.000 6 2][1 2 3][1 0 0 0 1 0 0 0 1][0.5 0 0]",  // a button word not an integer
        "6df2 1 1 [0 1.000 6 2][1 2 3][1 0 0 0 1 0 0 0 1][0 3.0 0]",  // a controller beyond -1..1
        "6df2 1 2 [0 1.000 6 2][1 2 3][1 0 0 0 1 0 0 0 1][0 0 0]",  // more than defined
        "6df2 2 1 [1 1.000 6 2][1 2 3][1 0 0 0 1 0 0 0 1][0 0 0]",  // not the i-th id (the SDK's rule)
        "3d 2 [1 1.000][1 2 3]",
        "fr",
        "fr twelve",
        "fr 12 13",
        "ts -5",
        "ts 1e12",
        "6dcal -1",
    };
    std::vector<std::string> lines = {"fr 7"};
    lines.insert(lines.end(), bad.begin(), bad.begin() + 10);
    lines.push_back("6d 1 [3 0.800][1 2 3 0 0 0][0 1 0 -1 0 0 0 0 1]");
    lines.insert(lines.end(), bad.begin() + 10, bad.end());
    lines.push_back("3d 2 [1 1.000][1 2 3][2 1.000][4 5 6]");
    lines.push_back("glcal 1");
    const DtrackFrame f = parse_dtrack(crlf(lines));
    EXPECT_EQ(f.malformed_lines, static_cast<int>(bad.size()));
    EXPECT_EQ(f.skipped_lines, 1);
    EXPECT_EQ(f.lines, static_cast<int>(bad.size()) + 4);
    EXPECT_EQ(f.frame.value_or(0), 7u);
    EXPECT_FALSE(f.timestamp_s.has_value());
    EXPECT_FALSE(f.calibrated_bodies.has_value());
    ASSERT_EQ(f.bodies.size(), 1u);
    EXPECT_EQ(f.bodies[0].id, 3);
    EXPECT_TRUE(f.flysticks.empty());
    EXPECT_EQ(f.markers, 2);
}

TEST(DtrackParse, BytesThatAreNoDtrackAtAllAreSkippedLinesAndNothingElse) {
    static const char bytes[] = "\x01\x02\xff garbage [[[ ]]]\r\n\r\n   \r\n\0fr 5\r\n";
    const std::string junk(bytes, sizeof bytes - 1);
    const DtrackFrame f = parse_dtrack(junk);
    EXPECT_EQ(f.lines, 1);
    EXPECT_EQ(f.skipped_lines, 1);
    EXPECT_FALSE(f.frame.has_value());  // after the NUL, which ends the datagram as in the SDK
}

TEST(DtrackAddress, TheFormIsAddrPortId) {
    auto a = parse_dtrack_address("5000");
    ASSERT_TRUE(a) << a.error().message;
    EXPECT_EQ(a->bind, "127.0.0.1");
    EXPECT_EQ(a->port, 5000);
    EXPECT_FALSE(a->id.has_value());
    a = parse_dtrack_address("0.0.0.0:5001#3");
    ASSERT_TRUE(a) << a.error().message;
    EXPECT_EQ(a->bind, "0.0.0.0");
    EXPECT_EQ(a->port, 5001);
    EXPECT_EQ(a->id.value_or(-1), 3);
    a = parse_dtrack_address("192.168.10.2:0");
    ASSERT_TRUE(a) << a.error().message;
    EXPECT_EQ(a->port, 0);
    for (const char* bad : {"", "host:5000", "1.2.3:5000", "1.2.3.256:5000", "01.2.3.4:5000", "65536", "-1", "50x",
                            "5000#", "5000#-1", "5000#a", ":5000", "1.2.3.4:", "99999999999999999999"}) {
        const auto r = parse_dtrack_address(bad);
        ASSERT_FALSE(r) << bad;
        EXPECT_NE(r.error().message.find("[ADDR:]PORT[#ID]"), std::string::npos) << r.error().message;
    }
}

// ---- The receiver over loopback ----

class Events {
public:
    void push(const NetEvent& e) {
        const std::lock_guard lock(mutex_);
        events_.push_back(e);
        cv_.notify_all();
    }
    // Waits until there are n events (at most 3 s) and returns them.
    std::vector<NetEvent> wait_for(std::size_t n) {
        std::unique_lock lock(mutex_);
        cv_.wait_for(lock, std::chrono::seconds(3), [&] { return events_.size() >= n; });
        return events_;
    }

private:
    std::mutex mutex_;
    std::condition_variable cv_;
    std::vector<NetEvent> events_;
};

void send_to(std::uint16_t port, const std::string& text) {
    const int s = ::socket(AF_INET, SOCK_DGRAM, 0);
    ASSERT_GE(s, 0);
    sockaddr_in to{};
    to.sin_family = AF_INET;
    to.sin_port = htons(port);
    to.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    EXPECT_EQ(::sendto(s, text.data(), text.size(), 0, reinterpret_cast<sockaddr*>(&to), sizeof to),
              static_cast<ssize_t>(text.size()));
    ::close(s);
}

TEST(DtrackReceiver, DatagramsOverLoopbackBecomeEvents) {
    SteadyClock clock;
    Events events;
    DtrackAddress address;  // 127.0.0.1, port 0: any free one
    auto r = DtrackReceiver::start(address, clock, [&](const NetEvent& e) { events.push(e); });
    ASSERT_TRUE(r) << r.error().message;
    auto& receiver = *r;
    ASSERT_NE(receiver->port(), 0);
    EXPECT_EQ(receiver->stats().state, "waiting for the server");

    // A second before midnight, then 20 ms of DTrack's clock later, just past it.
    send_to(receiver->port(),
            crlf({"fr 1", "ts 86399.990000", "6d 1 [0 1.000][1000 2000 -500 0 0 90][0 1 0 -1 0 0 0 0 1]",
                  "6df2 1 1 [0 1.000 6 2][10 20 30][1 0 0 0 1 0 0 0 1][5 0.5 -0.25]", kManual6dmt2}));
    auto got = events.wait_for(6);
    ASSERT_EQ(got.size(), 6u);
    EXPECT_EQ(got[0].kind, NetEvent::Kind::connected);
    EXPECT_NE(got[0].detail.find("127.0.0.1"), std::string::npos) << got[0].detail;
    // The body: millimetres made metres, 90 degrees about z.
    EXPECT_EQ(got[1].kind, NetEvent::Kind::pose);
    EXPECT_EQ(got[1].sensor, 0);
    EXPECT_TRUE(got[1].pose.tracked);
    EXPECT_DOUBLE_EQ(got[1].pose.position.x, 1.0);
    EXPECT_DOUBLE_EQ(got[1].pose.position.y, 2.0);
    EXPECT_DOUBLE_EQ(got[1].pose.position.z, -0.5);
    EXPECT_NEAR(got[1].pose.orientation.w, kS45, 1e-12);
    EXPECT_NEAR(got[1].pose.orientation.z, kS45, 1e-12);
    // The flystick: its pose, the buttons pressed in the first datagram (0 and 2), its controllers.
    EXPECT_EQ(got[2].kind, NetEvent::Kind::pose);
    EXPECT_DOUBLE_EQ(got[2].pose.position.z, 0.03);
    EXPECT_EQ(got[3].kind, NetEvent::Kind::button);
    EXPECT_EQ(got[3].index, 0);
    EXPECT_TRUE(got[3].pressed);
    EXPECT_EQ(got[4].kind, NetEvent::Kind::button);
    EXPECT_EQ(got[4].index, 2);
    EXPECT_EQ(got[5].kind, NetEvent::Kind::analog);
    EXPECT_EQ(got[5].values, (std::vector<double>{0.5, -0.25}));

    // Sent 50 ms later (more than the 20 ms between the stamps, so this datagram was slower
    // and the first one's delay stays the estimate): its time is the first's plus 20 ms,
    // across midnight. Both untracked; button 0 released and 1 pressed (5 -> 6).
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    send_to(receiver->port(), crlf({"fr 2", "ts 0.010000", "6d 1 [0 -1.000][0 0 0 0 0 0][0 0 0 0 0 0 0 0 0]",
                                    "6df2 1 1 [0 -1.000 6 2][0 0 0][0 0 0 0 0 0 0 0 0][6 0 0]"}));
    got = events.wait_for(11);
    ASSERT_EQ(got.size(), 11u);
    EXPECT_EQ(got[6].kind, NetEvent::Kind::pose);
    EXPECT_FALSE(got[6].pose.tracked);
    EXPECT_EQ(got[6].time - got[0].time, 20'000'000);
    EXPECT_FALSE(got[7].pose.tracked);
    EXPECT_EQ(got[8].kind, NetEvent::Kind::button);
    EXPECT_EQ(got[8].index, 0);
    EXPECT_FALSE(got[8].pressed);
    EXPECT_EQ(got[9].index, 1);
    EXPECT_TRUE(got[9].pressed);
    EXPECT_EQ(got[10].values, (std::vector<double>{0.0, 0.0}));
    for (std::size_t i = 1; i < got.size(); ++i) {
        EXPECT_GT(got[i].time, got[i - 1].time) << i;
        EXPECT_GE(got[i].arrival, got[i - 1].arrival) << i;
    }

    // A second of silence: disconnected; data again: connected again.
    got = events.wait_for(12);
    ASSERT_EQ(got.size(), 12u);
    EXPECT_EQ(got[11].kind, NetEvent::Kind::disconnected);
    EXPECT_GE(got[11].arrival - got[10].arrival, 1'000'000'000);
    EXPECT_EQ(receiver->stats().state, "silent");
    send_to(receiver->port(), "fr 3\r\n");
    got = events.wait_for(13);
    ASSERT_EQ(got.size(), 13u);
    EXPECT_EQ(got[12].kind, NetEvent::Kind::connected);

    const NetStats stats = receiver->stats();
    EXPECT_EQ(stats.state, "receiving");
    EXPECT_EQ(stats.messages, 10u);  // 5 + 4 + 1 lines
    EXPECT_EQ(stats.unknown, 1u);  // 6dmt2
    EXPECT_EQ(stats.malformed, 0u);
    EXPECT_EQ(stats.reconnects, 1u);
    EXPECT_EQ(stats.sensors, (std::vector<int>{0}));

    // Destroyed, it stops within a poll period (100 ms) and some.
    const auto before = std::chrono::steady_clock::now();
    receiver.reset();
    EXPECT_LT(std::chrono::steady_clock::now() - before, std::chrono::milliseconds(500));
}

TEST(DtrackReceiver, ABindThatFailsNamesTheAddressAndWhy) {
    SteadyClock clock;
    auto first = DtrackReceiver::start(DtrackAddress{}, clock, [](const NetEvent&) {});
    ASSERT_TRUE(first) << first.error().message;
    DtrackAddress same;
    same.port = (*first)->port();
    const auto second = DtrackReceiver::start(same, clock, [](const NetEvent&) {});
    ASSERT_FALSE(second);
    const std::string& m = second.error().message;
    EXPECT_NE(m.find("127.0.0.1:" + std::to_string(same.port)), std::string::npos) << m;
    EXPECT_NE(m.find("another program"), std::string::npos) << m;

    DtrackAddress foreign;
    foreign.bind = "192.0.2.1";  // TEST-NET-1 (RFC 5737): no machine's own address
    const auto third = DtrackReceiver::start(foreign, clock, [](const NetEvent&) {});
    ASSERT_FALSE(third);
    EXPECT_NE(third.error().message.find("192.0.2.1:0"), std::string::npos) << third.error().message;
    EXPECT_NE(third.error().message.find("not an address of this machine"), std::string::npos) << third.error().message;
}

}  // namespace
}  // namespace vergence::devices::net
