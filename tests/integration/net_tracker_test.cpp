// Network trackers through the CLI (issue 17), on 127.0.0.1 only, against the test peers
// (tests/support/vrpn_peer.h, dtrack_sender.h: written from the protocol facts, not from the
// client's code): what a recording keeps of a VRPN tracker's head and hand is exactly what the
// server sent, in both of VRPN's connection modes, mapped by --tracker-transform; button
// changes arrive in order; a server that goes away and comes back is a hotplug; garbage is
// skipped; DTrack bodies (mm made metres, the matrix made a rotation) and a flystick drive the
// demo and a body that loses tracking gives no poses while it is lost.
#include <gtest/gtest.h>

#include <arpa/inet.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include <glm/gtc/quaternion.hpp>
#include <nlohmann/json.hpp>

#include "tests/support/process.h"

namespace vergence::test {
namespace {

using nlohmann::json;
namespace fs = std::filesystem;

struct Pose7 {
    double v[7];  // x y z qx qy qz qw
    bool operator==(const Pose7& o) const {
        for (int i = 0; i < 7; ++i)
            if (v[i] != o.v[i]) return false;
        return true;
    }
};

// The served Pos_Quat poses of one sensor, in the order sent (the peer's log).
std::vector<Pose7> served(const std::string& log, int sensor) {
    std::vector<Pose7> out;
    std::istringstream in(file_text(log));
    std::string line;
    while (std::getline(in, line)) {
        std::istringstream w(line);
        std::string kind, stamp, t, name;
        int s = -1;
        if (!(w >> kind >> stamp >> t >> name >> s) || kind != "pos_quat" || s != sensor) continue;
        Pose7 p{};
        for (double& x : p.v) w >> x;
        out.push_back(p);
    }
    return out;
}

// A TUM stream's poses and times.
struct Tum {
    std::vector<double> t;
    std::vector<Pose7> poses;
};
Tum tum(const std::string& path) {
    Tum out;
    std::istringstream in(file_text(path));
    std::string line;
    while (std::getline(in, line)) {
        if (line.empty() || line[0] == '#') continue;
        std::istringstream w(line);
        double t = 0;
        Pose7 p{};
        w >> t;
        for (double& x : p.v) w >> x;
        out.t.push_back(t);
        out.poses.push_back(p);
    }
    return out;
}

// Every recorded pose is one served, in order, with none skipped once the first arrived.
::testing::AssertionResult a_run_of(const std::vector<Pose7>& recorded, const std::vector<Pose7>& sent) {
    if (recorded.empty()) return ::testing::AssertionFailure() << "nothing recorded";
    std::size_t k = 0;
    while (k < sent.size() && !(sent[k] == recorded[0])) ++k;
    if (k == sent.size()) return ::testing::AssertionFailure() << "the first recorded pose was never served";
    for (std::size_t i = 0; i < recorded.size(); ++i)
        if (k + i >= sent.size() || !(sent[k + i] == recorded[i]))
            return ::testing::AssertionFailure() << "recorded pose " << i << " is not the served one after it";
    return ::testing::AssertionSuccess();
}

::testing::AssertionResult strictly_increasing(const std::vector<double>& t) {
    for (std::size_t i = 1; i < t.size(); ++i)
        if (!(t[i] > t[i - 1])) return ::testing::AssertionFailure() << "time " << i << " does not increase";
    return ::testing::AssertionSuccess();
}

// A VRPN test server in the background; its port once it listens.
struct VrpnServer {
    std::string dir;
    std::unique_ptr<BackgroundProcess> process;
    int port = 0;
    VrpnServer(const std::string& folder, std::vector<std::string> args) : dir(folder) {
        std::vector<std::string> argv = {
            VERGENCE_VRPN_TEST_SERVER, "--port",     "0", "--port-file", dir + "/port", "--log",
            dir + "/served.log",       "--duration", "60"};
        argv.insert(argv.end(), args.begin(), args.end());
        process = std::make_unique<BackgroundProcess>(argv);
        if (wait_until([&] { return fs::exists(dir + "/port"); }, 20)) port = std::stoi(file_text(dir + "/port"));
    }
    ~VrpnServer() {
        if (process) process->signal(SIGTERM);
    }
};

ProcessResult vergence(std::vector<std::string> args) {
    args.insert(args.begin(), vergence_binary());
    args.insert(args.begin(), "60");
    args.insert(args.begin(), "timeout");
    return run_process(args);
}

class VrpnModes : public ::testing::TestWithParam<bool> {};

TEST_P(VrpnModes, TheHeadAndHandRecordedAreExactlyWhatTheServerSent) {
    const bool tcp = GetParam();
    const std::string dir = scratch_dir(tcp ? "net_vrpn_tcp" : "net_vrpn_lob");
    VrpnServer server(dir, {"--tracker", "Tracker0:2:200"});
    ASSERT_GT(server.port, 0) << "the server did not start";
    const std::string at = std::string(tcp ? "tcp://" : "") + "127.0.0.1:" + std::to_string(server.port);
    const ProcessResult r =
        vergence({"record", "--out", dir + "/session", "--", "demo", "helicopter", "--headless", "--size", "64x36",
                  "--no-frames", "--frames", "120", "--tracker", "vrpn:Tracker0@" + at, "--hand",
                  "vrpn:Tracker0@" + at + "#1", "--out", dir + "/out"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    server.process->signal(SIGTERM);
    server.process->wait();
    const Tum head = tum(dir + "/session/head.tum"), hand = tum(dir + "/session/hand.tum");
    EXPECT_GT(head.poses.size(), 100u) << "200 Hz for 120 frames at 90 Hz";
    EXPECT_TRUE(a_run_of(head.poses, served(dir + "/served.log", 0)));
    EXPECT_TRUE(a_run_of(hand.poses, served(dir + "/served.log", 1)));
    EXPECT_TRUE(strictly_increasing(head.t));
    EXPECT_TRUE(strictly_increasing(hand.t));
    // The lob mode's reports come over UDP (the server says where it sent them).
    EXPECT_EQ(file_text(dir + "/served.log").find("\nudp ") != std::string::npos, !tcp);
}

INSTANTIATE_TEST_SUITE_P(NetTracker, VrpnModes, ::testing::Values(false, true),
                         [](const auto& p) { return p.param ? "TcpOnly" : "ConnectBackWithUdp"; });

TEST(NetTracker, TheTrackerTransformMapsEveryPoseIntoTrackingSpace) {
    const std::string dir = scratch_dir("net_vrpn_transform");
    VrpnServer server(dir, {"--tracker", "Tracker0:1:100"});
    ASSERT_GT(server.port, 0);
    // A z-up room whose origin is on the floor: 90 degrees about x (y up becomes z up) and
    // 1.2 m down: p' = R p + t.
    const double s = std::sqrt(0.5);
    const ProcessResult r = vergence(
        {"record", "--out", dir + "/session", "--", "demo", "helicopter", "--headless", "--size", "64x36",
         "--no-frames", "--frames", "60", "--tracker", "vrpn:Tracker0@tcp://127.0.0.1:" + std::to_string(server.port),
         "--tracker-transform", "0,-1.2,0,0.70710678118654757,0,0,0.70710678118654757", "--out", dir + "/out"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    server.process->signal(SIGTERM);
    server.process->wait();
    const Tum head = tum(dir + "/session/head.tum");
    const std::vector<Pose7> sent = served(dir + "/served.log", 0);
    ASSERT_GT(head.poses.size(), 20u);
    const glm::dquat rx(s, s, 0, 0);
    std::size_t matched = 0;
    for (const Pose7& rec : head.poses)
        for (const Pose7& p : sent) {
            // By hand: R about x by 90 degrees takes (x, y, z) to (x, -z, y).
            const glm::dvec3 want(p.v[0], -p.v[2] - 1.2, p.v[1]);
            if (std::abs(rec.v[0] - want.x) > 1e-9 || std::abs(rec.v[1] - want.y) > 1e-9 ||
                std::abs(rec.v[2] - want.z) > 1e-9)
                continue;
            const glm::dquat q = rx * glm::dquat(p.v[6], p.v[3], p.v[4], p.v[5]);
            EXPECT_NEAR(std::abs(glm::dot(q, glm::dquat(rec.v[6], rec.v[3], rec.v[4], rec.v[5]))), 1.0, 1e-9);
            ++matched;
            break;
        }
    EXPECT_EQ(matched, head.poses.size()) << "every recorded pose is a served one, transformed";
}

// The buttons of a controller's hid-recorder stream (the network gamepad's 20-byte report:
// eight 16-bit axes, then 32 buttons, button 1 in bit 0 of byte 16), one entry per report.
std::vector<std::pair<bool, bool>> first_two_buttons(const std::string& hid) {
    std::vector<std::pair<bool, bool>> out;
    std::istringstream in(file_text(hid));
    std::string line;
    while (std::getline(in, line)) {
        if (line.rfind("E: ", 0) != 0) continue;
        std::istringstream w(line.substr(3));
        std::string t;
        int n = 0;
        w >> t >> n;
        std::vector<int> bytes(static_cast<std::size_t>(n));
        for (int& b : bytes) w >> std::hex >> b;
        if (n < 17) continue;
        out.emplace_back((bytes[16] & 1) != 0, (bytes[16] & 2) != 0);
    }
    return out;
}

TEST(NetTracker, AVrpnControllersButtonChangesArriveInOrderAndItsChannelsAreItsAxes) {
    const std::string dir = scratch_dir("net_vrpn_buttons");
    // A wand: its buttons and its analog channels (a joystick at 0.5, -0.25) under one name.
    VrpnServer server(dir, {"--tracker", "Tracker0:1:100", "--buttons", "Wand:4:0.3@0=1,0.5@1=1,0.7@0=0,0.9@1=0",
                            "--analog", "Wand:2:50:0=0.5/-0.25"});
    ASSERT_GT(server.port, 0);
    const std::string at = "127.0.0.1:" + std::to_string(server.port);
    const ProcessResult r = vergence({"record", "--out", dir + "/session", "--", "demo", "helicopter", "--headless",
                                      "--size", "64x36", "--no-frames", "--frames", "150", "--tracker",
                                      "vrpn:Tracker0@" + at, "--controller", "vrpn:Wand@" + at, "--out", dir + "/out"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const auto reports = first_two_buttons(dir + "/session/controller.hid");
    const std::vector<std::pair<bool, bool>> want = {{true, false}, {true, true}, {false, true}, {false, false}};
    // The button states of a new connection may come first (all released): skip those.
    std::vector<std::pair<bool, bool>> changes;
    for (const auto& b : reports)
        if (changes.empty() ? b != std::pair{false, false} : b != changes.back()) changes.push_back(b);
    EXPECT_EQ(changes, want);
    // Channels 0 and 1 are the pad's X and Y: round(0.5 * 32767) = 16384, round(-0.25 * 32767)
    // = -8192, little-endian.
    EXPECT_NE(file_text(dir + "/session/controller.hid").find(" 20 00 40 00 e0 "), std::string::npos);
}

TEST(NetTracker, AServerThatGoesAndComesBackIsAHotplugAndTheRunGoesOn) {
    const std::string dir = scratch_dir("net_vrpn_restart");
    VrpnServer server(dir, {"--tracker", "Tracker0:1:100", "--restart-at", "0.8:0.6"});
    ASSERT_GT(server.port, 0);
    const ProcessResult r =
        vergence({"record", "--out", dir + "/session", "--", "demo", "helicopter", "--headless", "--size", "64x36",
                  "--no-frames", "--frames", "500", "--tracker",
                  "vrpn:Tracker0@tcp://127.0.0.1:" + std::to_string(server.port), "--out", dir + "/out"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NE(r.err.find(": removed"), std::string::npos) << r.err;
    // Two streams of the head: before the server went and after it came back, each exactly
    // what was served, the second later than the first.
    const Tum before = tum(dir + "/session/head.tum"), after = tum(dir + "/session/head-2.tum");
    ASSERT_FALSE(before.poses.empty());
    ASSERT_FALSE(after.poses.empty()) << "the device did not come back";
    const std::vector<Pose7> sent = served(dir + "/served.log", 0);
    EXPECT_TRUE(a_run_of(before.poses, sent));
    EXPECT_TRUE(a_run_of(after.poses, sent));
    EXPECT_GT(after.t.front(), before.t.back() + 0.5) << "the server was away 0.6 s";
}

TEST(NetTracker, GarbageAmongTheReportsIsSkippedAndTheGoodOnesArriveExactly) {
    const std::string dir = scratch_dir("net_vrpn_garbage");
    VrpnServer server(dir, {"--tracker", "Tracker0:1:200", "--garbage", "--garbage-every", "3"});
    ASSERT_GT(server.port, 0);
    const ProcessResult r = vergence({"record", "--out", dir + "/session", "--", "demo", "helicopter", "--headless",
                                      "--size", "64x36", "--no-frames", "--frames", "120", "--tracker",
                                      "vrpn:Tracker0@127.0.0.1:" + std::to_string(server.port), "--out", dir + "/out"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NE(file_text(dir + "/served.log").find("\ngarbage "), std::string::npos);
    // The device's status says so (once: a change of status is said as it happens).
    EXPECT_NE(r.err.find("skipping malformed reports"), std::string::npos) << r.err;
    const Tum head = tum(dir + "/session/head.tum");
    ASSERT_GT(head.poses.size(), 50u);
    // No NaN pose and no cut one reached the recording: every pose is a good served one.
    std::vector<Pose7> all = served(dir + "/served.log", 0);
    for (const Pose7& p : head.poses) {
        bool found = false;
        for (const Pose7& s : all) found = found || s == p;
        EXPECT_TRUE(found);
    }
}

TEST(NetTracker, DevicesListsTheNetworkDevicesTheirStateAndTheSensorsSeen) {
    const std::string dir = scratch_dir("net_vrpn_devices");
    VrpnServer server(dir, {"--tracker", "Tracker0:3:100", "--buttons", "Button0:4"});
    ASSERT_GT(server.port, 0);
    const std::string at = "127.0.0.1:" + std::to_string(server.port);
    const ProcessResult r = vergence({"devices", "--json", "--tracker", "vrpn:Tracker0@" + at, "--hand",
                                      "vrpn:Tracker0@" + at + "#2", "--controller", "vrpn:Button0@" + at});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const json j = json::parse(r.out);
    std::map<std::string, std::string> roles;  // role -> driver
    for (const json& d : j["devices"])
        if (d["source"] == "net") roles[d["role"]] = d["driver"];
    EXPECT_EQ(roles, (std::map<std::string, std::string>{
                         {"controller", "hid-generic"}, {"hand", "pose-stream"}, {"head", "pose-stream"}}));
    ASSERT_EQ(j["network"].size(), 2u) << "one client per VRPN device";
    for (const json& n : j["network"]) {
        EXPECT_EQ(n["malformed"], 0);
        if (n["address"] == "vrpn:Tracker0@" + at) {
            EXPECT_EQ(n["sensors"], json({0, 1, 2}));
            EXPECT_NE(n["state"].get<std::string>().find("receiving"), std::string::npos) << n.dump();
        }
    }
}

// A UDP port free on 127.0.0.1 now (the receiver binds it right after).
int free_udp_port() {
    const int fd = socket(AF_INET, SOCK_DGRAM, 0);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a);
    socklen_t len = sizeof a;
    getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len);
    close(fd);
    return ntohs(a.sin_port);
}

TEST(NetTracker, DtrackBodiesInMillimetresAndAFlystickDriveTheDemo) {
    const std::string dir = scratch_dir("net_dtrack");
    const int port = free_udp_port();
    // Body 0 still at (100, -200, 1500) mm turned 90 degrees about z; body 1 lost from 0.4 to
    // 0.9 s; a flystick with button 0 held from 0.3 to 0.6 s and its joystick at (0.5, -0.25).
    BackgroundProcess sender({VERGENCE_DTRACK_TEST_SENDER, "--port", std::to_string(port), "--rate", "60", "--body",
                              "id=0,pos=0.1/-0.2/1.5,axis=0/0/1,deg=90", "--body", "id=1,pos=0/1/2,lost=0.4-0.9",
                              "--flystick", "pos=0/0/1,press=0@0.3-0.6,joy=0.5/-0.25", "--duration", "30", "--log",
                              dir + "/sent.log"});
    ASSERT_TRUE(sender.started());
    const std::string at = "dtrack:127.0.0.1:" + std::to_string(port);
    const ProcessResult r =
        vergence({"record", "--out",   dir + "/session", "--",       "demo",  "helicopter", "--headless",
                  "--size", "64x36",   "--no-frames",    "--frames", "150",   "--tracker",  at + "#0",
                  "--hand", at + "#1", "--controller",   at + "#0",  "--out", dir + "/out"});
    sender.signal(SIGTERM);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const Tum head = tum(dir + "/session/head.tum");
    ASSERT_GT(head.poses.size(), 30u);
    const double h = std::sqrt(0.5);
    for (const Pose7& p : head.poses) {
        EXPECT_DOUBLE_EQ(p.v[0], 0.1);
        EXPECT_DOUBLE_EQ(p.v[1], -0.2);
        EXPECT_DOUBLE_EQ(p.v[2], 1.5);
        // The quaternion of 90 degrees about z, to the matrix's six decimals.
        EXPECT_NEAR(std::abs(glm::dot(glm::dquat(p.v[6], p.v[3], p.v[4], p.v[5]), glm::dquat(h, 0, 0, h))), 1.0, 1e-6);
    }
    // While body 1 was lost no pose came (its device said so): a gap of about half a second in
    // its stream.
    EXPECT_NE(r.err.find("(hand): not tracked"), std::string::npos) << r.err;
    const Tum hand = tum(dir + "/session/hand.tum");
    ASSERT_GT(hand.t.size(), 30u);
    double gap = 0;
    for (std::size_t i = 1; i < hand.t.size(); ++i) gap = std::max(gap, hand.t[i] - hand.t[i - 1]);
    EXPECT_NEAR(gap, 0.5, 0.05);
    // The flystick: button 0 pressed, then released; its joystick on the pad's X and Y.
    const auto buttons = first_two_buttons(dir + "/session/controller.hid");
    std::vector<bool> changes;
    for (const auto& b : buttons)
        if (changes.empty() || b.first != changes.back()) changes.push_back(b.first);
    if (!changes.empty() && !changes.front()) changes.erase(changes.begin());
    EXPECT_EQ(changes, (std::vector<bool>{true, false}));
    EXPECT_NE(file_text(dir + "/session/controller.hid").find(" 00 40 00 e0 "), std::string::npos)
        << "X = round(0.5 * 32767) = 16384 (00 40), Y = round(-0.25 * 32767) = -8192 (00 e0)";
}

}  // namespace
}  // namespace vergence::test
