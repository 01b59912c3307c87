// Recording and replaying through the CLI: a session recorded from the demo replays bit for
// bit (frame hashes, head poses, channel values), the check catches a difference, pacing does
// not change the result, a recording killed with SIGKILL still loads, and the committed
// sessions in tests/replay pass their checks; a hand controller's picks and drags replay
// to the same events and transforms.
#include <gtest/gtest.h>

#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>

#include <chrono>
#include <cmath>
#include <fstream>
#include <thread>

#include <glm/vec3.hpp>
#include <nlohmann/json.hpp>

#include "base/clock.h"
#include "devices/replay/replay_source.h"
#include "tests/support/process.h"

extern char** environ;

namespace vergence::test {
namespace {

using nlohmann::json;

json load(const std::string& path) {
    std::ifstream in(path);
    return json::parse(in);
}

std::string script_file(const std::string& dir) {
    const std::string p = dir + "/pad.txt";
    std::ofstream(p) << "0 axis y -0.5\n0.2 axis x 0.4\n0.3 press 1\n0.35 release 1\n0.5 press 3\n0.55 release 3\n"
                        "0.6 hat e\n0.7 axis y 0\n";
    return p;
}

ProcessResult vergence(std::vector<std::string> args) {
    args.insert(args.begin(), vergence_binary());
    return run_process(args);
}

class RecordReplay : public ::testing::Test {
protected:
    void SetUp() override {
        // One folder per test: ctest runs them in parallel.
        dir_ = scratch_dir(std::string("record_replay_") + ::testing::UnitTest::GetInstance()->current_test_info()->name());
        const auto r = vergence({"record", "--out", dir_ + "/session", "--duration", "1", "--", "demo", "helicopter",
                                 "--controller", "sim:" + script_file(dir_), "--size", "96x54", "--no-frames",
                                 "--headless", "--out", dir_ + "/live"});
        ASSERT_EQ(r.exit_code, 0) << r.err;
    }
    std::string dir_;
};

TEST_F(RecordReplay, ReplaysBitIdenticallyToTheRecordedRun) {
    const json session = load(dir_ + "/session/session.json");
    ASSERT_EQ(session["devices"].size(), 2u);
    EXPECT_EQ(session["devices"][0]["stream"], "head.tum");
    EXPECT_EQ(session["devices"][1]["stream"], "controller.hid");
    EXPECT_EQ(session["software"].get<std::string>().rfind("vergence ", 0), 0u);
    EXPECT_NEAR(session["duration_s"].get<double>(), 90 / 90.0, 0.02);

    auto a = vergence({"replay", dir_ + "/session", "--max-speed", "--write-expected", dir_ + "/expected.json",
                       "--out", dir_ + "/replay_a"});
    ASSERT_EQ(a.exit_code, 0) << a.err;
    auto b = vergence({"replay", dir_ + "/session", "--max-speed", "--check", dir_ + "/expected.json", "--out",
                       dir_ + "/replay_b"});
    ASSERT_EQ(b.exit_code, 0) << b.err;
    EXPECT_NE(b.out.find("check: all 90 frames equal"), std::string::npos) << b.out;

    const json live = load(dir_ + "/live/stats.json"), ra = load(dir_ + "/replay_a/stats.json"),
               rb = load(dir_ + "/replay_b/stats.json");
    ASSERT_EQ(live["frame_hashes"].size(), 90u);
    EXPECT_EQ(ra["frame_hashes"], live["frame_hashes"]);  // the replay is the live run, pixel for pixel
    EXPECT_EQ(rb["frame_hashes"], ra["frame_hashes"]);
    // The controller really drove the run: button 3 raised the IPD, button 1 moved the mode on.
    EXPECT_DOUBLE_EQ(ra["per_frame"].back()["ipd_mm"].get<double>(), 64.0);
    EXPECT_EQ(ra["per_frame"].back()["mode"], "anaglyph-plain");
    const json e = load(dir_ + "/expected.json");
    EXPECT_DOUBLE_EQ(e["frames"][40]["channels"]["controller/x"].get<double>(), 13107.0 * 2 / 65534);
    EXPECT_EQ(e["frames"][40]["head"]["origin"], "predicted");
}

TEST_F(RecordReplay, TheCheckReportsTheFirstDifference) {
    ASSERT_EQ(vergence({"replay", dir_ + "/session", "--max-speed", "--write-expected", dir_ + "/expected.json",
                        "--no-frames", "--out", dir_ + "/r"})
                  .exit_code,
              0);
    json e = load(dir_ + "/expected.json");
    e["frames"][17]["channels"]["controller/x"] = 0.123;
    std::ofstream(dir_ + "/tampered.json") << e.dump();
    const auto r = vergence({"replay", dir_ + "/session", "--max-speed", "--check", dir_ + "/tampered.json",
                             "--no-frames", "--out", dir_ + "/r2"});
    EXPECT_EQ(r.exit_code, 1);
    // One line says what differs (the parallax warning may come before it).
    const auto l = lines(r.err);
    ASSERT_FALSE(l.empty());
    EXPECT_NE(l.back().find("replay check failed"), std::string::npos) << r.err;
    EXPECT_NE(l.back().find("frame 17: channel controller/x is 0, expected 0.123"), std::string::npos) << l.back();
}

TEST_F(RecordReplay, PacedReplayGivesTheSameFrames) {
    ASSERT_EQ(vergence({"replay", dir_ + "/session", "--max-speed", "--out", dir_ + "/fast", "--no-frames"}).exit_code, 0);
    const auto t0 = std::chrono::steady_clock::now();
    ASSERT_EQ(vergence({"replay", dir_ + "/session", "--speed", "4", "--out", dir_ + "/paced", "--no-frames"}).exit_code, 0);
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    EXPECT_GE(wall, 1.0 / 4 * 0.9);  // a 1 s session at 4x takes at least a quarter second
    EXPECT_EQ(load(dir_ + "/fast/stats.json")["frame_hashes"], load(dir_ + "/paced/stats.json")["frame_hashes"]);
}

TEST_F(RecordReplay, TheTrackerAloneFromASession) {
    // --tracker replay:DIR takes only the head stream: the run sees the recorded head but no
    // controller, so its IPD stays at 63 mm.
    const auto r = vergence({"demo", "helicopter", "--tracker", "replay:" + dir_ + "/session", "--size", "96x54",
                             "--frames", "90", "--no-frames", "--headless", "--out", dir_ + "/head_only"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const json s = load(dir_ + "/head_only/stats.json");
    EXPECT_DOUBLE_EQ(s["per_frame"].back()["ipd_mm"].get<double>(), 63.0);
    const auto d = vergence({"devices", "--json", "--session", dir_ + "/session"});
    ASSERT_EQ(d.exit_code, 0) << d.err;
    const json dev = json::parse(d.out);
    ASSERT_EQ(dev["devices"].size(), 1u);  // only the head
    EXPECT_EQ(dev["devices"][0]["driver"], "pose-stream");
}

TEST(RecordKill, AKilledRecordingLoadsWithAllCompleteRecords) {
    const std::string dir = scratch_dir("record_kill");
    const std::string script = script_file(dir);
    std::vector<std::string> args = {vergence_binary(), "record", "--out", dir + "/session", "--duration", "10000",
                                     "--", "demo", "helicopter", "--controller", "sim:" + script, "--size", "32x18",
                                     "--no-frames", "--headless", "--out", dir + "/frames"};
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    pid_t pid = 0;
    ASSERT_EQ(posix_spawn(&pid, argv[0], nullptr, nullptr, argv.data(), environ), 0);
    // Wait until the recording has a few hundred poses, then kill it without warning.
    const std::string tum = dir + "/session/head.tum";
    for (int i = 0; i < 200; ++i) {
        std::this_thread::sleep_for(std::chrono::milliseconds(50));
        std::ifstream in(tum, std::ios::ate);
        if (in && in.tellg() > 60'000) break;
    }
    kill(pid, SIGKILL);
    int status = 0;
    waitpid(pid, &status, 0);
    ASSERT_TRUE(WIFSIGNALED(status));
    VirtualClock clock(0);
    auto src = devices::replay::ReplaySource::open(dir + "/session", clock, 0);
    ASSERT_TRUE(src) << src.error().message;  // every complete record is there; a cut last line is only a warning
    EXPECT_GT((*src)->duration(), 200 * kNanosPerMilli);
    // Whatever was cut, at most the last line of each stream went.
    EXPECT_LE((*src)->warnings().size(), 3u);
}

TEST(CommittedSessions, ControllerFlightPassesItsCheck) {
    const std::string s = source_dir() + "/tests/replay/controller-flight";
    const auto r = vergence({"replay", s, "--max-speed", "--check", s + "/expected.json", "--no-frames", "--out",
                             scratch_dir("committed_controller_flight")});
    EXPECT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NE(r.out.find("check: all 113 frames equal"), std::string::npos) << r.out;
}

// The example wheel and pedals (examples/can) drive the demo from a candump log; the
// recording carries the CAN stream, the description and the DBC, and replays pixel for pixel.
TEST(CanSession, TheExampleWheelDrivesTheDemoAndReplaysIdentically) {
    const std::string dir = scratch_dir("can_session"), ex = source_dir() + "/examples/can/";
    const auto rec = vergence({"record", "--out", dir + "/session", "--duration", "3", "--", "demo", "helicopter", "--can",
                               ex + "wheel.json", "--can-log", ex + "drive.log", "--size", "96x54", "--no-frames",
                               "--headless", "--out", dir + "/live"});
    ASSERT_EQ(rec.exit_code, 0) << rec.err;
    const json session = load(dir + "/session/session.json");
    ASSERT_EQ(session["devices"].size(), 2u);
    EXPECT_EQ(session["devices"][1]["kind"], "can");
    EXPECT_EQ(session["devices"][1]["interface"], "vcan0");
    EXPECT_EQ(session["devices"][1]["stream"], "controller.log");
    EXPECT_TRUE(std::ifstream(dir + "/session/wheel.dbc").good());
    EXPECT_EQ(load(dir + "/session/can-device.json")["dbc"], "wheel.dbc");

    const auto rp = vergence({"replay", dir + "/session", "--max-speed", "--write-expected", dir + "/expected.json", "--out",
                              dir + "/replay"});
    ASSERT_EQ(rp.exit_code, 0) << rp.err;
    const json live = load(dir + "/live/stats.json"), replay = load(dir + "/replay/stats.json");
    ASSERT_EQ(live["frame_hashes"].size(), 270u);
    EXPECT_EQ(replay["frame_hashes"], live["frame_hashes"]);

    // Frame 180 opens at 2 s: the last WheelState before it is k = 199 of make_drive_log.py
    // (the frames at exactly 2.0 s arrive with the slot), 90 sin(2 pi t / 8) degrees onto [-450, 450] -> [-1, 1].
    const json e = load(dir + "/expected.json");
    const double steering = e["frames"][180]["channels"]["controller/steering"].get<double>();
    bool matched = false;
    for (int k : {199, 200}) {
        const double deg = std::round(90 * std::sin(2 * M_PI * (k / 100.0) / 8) / 0.1) * 0.1;
        matched |= std::abs(steering - ((deg + 450) / 900 * 2 - 1)) < 1e-9;
    }
    EXPECT_TRUE(matched) << steering;
    // The right paddle (2.0 s to 2.1 s) is button 1: the output mode moved on.
    EXPECT_EQ(replay["per_frame"][0]["mode"], "anaglyph");
    EXPECT_EQ(replay["per_frame"].back()["mode"], "anaglyph-plain");
    // And the wheel moved the viewer: without it the last frame differs.
    const auto still = vergence({"demo", "helicopter", "--frames", "270", "--size", "96x54", "--no-frames", "--headless",
                                 "--out", dir + "/still"});
    ASSERT_EQ(still.exit_code, 0) << still.err;
    EXPECT_NE(load(dir + "/still/stats.json")["frame_hashes"].back(), live["frame_hashes"].back());
    EXPECT_EQ(load(dir + "/still/stats.json")["frame_hashes"][0], live["frame_hashes"][0]);
}

TEST(CanSession, ACanLogNeedsItsDevice) {
    const auto r = vergence({"demo", "helicopter", "--can-log", source_dir() + "/examples/can/drive.log", "--frames", "1",
                             "--no-render"});
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_NE(r.err.find("--can-log needs --can"), std::string::npos) << r.err;
}

TEST(CanSession, AMissingInterfaceIsSaidAndTheDemoRunsOn) {
    const auto r = vergence({"demo", "helicopter", "--can", source_dir() + "/examples/can/wheel.json", "--frames", "3",
                             "--no-render", "--headless", "--out", scratch_dir("can_missing")});
    EXPECT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NE(r.err.find("vergence: warning: "), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("the demo runs and waits for it"), std::string::npos) << r.err;
}

// The example hand controller (examples/interaction) picks, carries and drops in the pick
// scene; recorded, the session replays to the same events and the same final transforms,
// both worked out here from the example's keyframes and button times. The scene has 10
// world units per metre of tracking space; fixed steps are at 120 Hz, step k at k / 120 s.
TEST(PickSession, TheExampleHandGrabsDragsAndDropsTheSameOnReplay) {
    const std::string dir = scratch_dir("pick_session"), ex = source_dir() + "/examples/interaction/";
    const auto rec = vergence({"record", "--out", dir + "/session", "--duration", "6", "--", "demo", "pick", "--hand",
                               "sim:" + ex + "hand.tum", "--controller", "sim:" + ex + "buttons.txt", "--tracker",
                               "sim:still", "--size", "96x54", "--no-frames", "--headless", "--out", dir + "/live"});
    ASSERT_EQ(rec.exit_code, 0) << rec.err;
    EXPECT_TRUE(std::ifstream(dir + "/session/hand.tum").good());
    const auto rp = vergence({"replay", dir + "/session", "--max-speed", "--out", dir + "/replay"});
    ASSERT_EQ(rp.exit_code, 0) << rp.err;

    // Grab (button 5) from 1.0 s to 3.25 s, drag (button 6) from 4.5 s to 5.75 s.
    // The hand carries the cube right at 0.23 m/s from 1 s: its right face (x = -1.1) meets
    // the sphere (x from 1.0) after 2.1 world units, 0.21 m, at 1 + 0.21 / 0.23 = 1.9130 s,
    // step ceil(229.57) = 230; going back at 0.46 m/s from 2 s (hand x from 0.08), they part
    // when the hand is back at x = 0.06, at 2 + 0.02 / 0.46 = 2.0435 s, step ceil(245.2) = 246.
    const std::vector<std::string> expected_lines = {
        "pick grab: cube place (cube) by the hand at step 120",
        "collision entry: cube and sphere at step 230",
        "collision exit: cube and sphere at step 246",
        "drop grab: cube place (cube) by the hand at step 390",
        "pick translate: sphere place (sphere) by the hand at step 540",
        "drop translate: sphere place (sphere) by the hand at step 690",
    };
    // The cube's world matrix: hand at release (-0.5, 0, 2.5) turned 30 degrees about y,
    // times the hand at the press (-1.5, -0.75, 3) inverted, times the cube's (-1.5, -0.75, 0):
    // origin (-0.5, 0, 2.5) + Ry(30)(0, 0, -3) = (-0.5 - 3 sin 30, 0, 2.5 - 3 cos 30).
    const glm::dvec3 cube(-0.5 - 3 * std::sin(M_PI / 6), 0, 2.5 - 3 * std::cos(M_PI / 6));
    // The sphere follows the laser pointer: the hand rises 0.1 m, the ray 1 world unit.
    const glm::dvec3 sphere(1.5, -0.65 + 1.0, 0);
    for (const auto* run : {&rec, &rp}) {
        std::vector<std::string> got;
        for (const std::string& l : lines(run->out))
            if (l.rfind("pick ", 0) == 0 || l.rfind("drop ", 0) == 0 || l.rfind("collision ", 0) == 0)
                got.push_back(l.substr(0, l.find(l[0] == 'c' ? " (t =" : ", [")));
        EXPECT_EQ(got, expected_lines) << run->out;
    }
    for (const char* which : {"/live", "/replay"}) {
        const json s = load(dir + which + "/stats.json");
        const json& moved = s["interaction"]["moved"];
        for (int i = 0; i < 3; ++i) {
            EXPECT_NEAR(moved["cube place"]["position"][i].get<double>(), cube[i], 1e-6) << which;
            EXPECT_NEAR(moved["sphere place"]["position"][i].get<double>(), sphere[i], 1e-6) << which;
        }
        // A 30 degree turn about y: (cos 15, 0, sin 15, 0) as w, x, y, z.
        EXPECT_NEAR(moved["cube place"]["orientation"][0].get<double>(), std::cos(M_PI / 12), 1e-9);
        EXPECT_NEAR(moved["cube place"]["orientation"][2].get<double>(), std::sin(M_PI / 12), 1e-9);
        EXPECT_EQ(s["interaction"]["events"].size(), 4u);
    }
    EXPECT_EQ(load(dir + "/live/stats.json")["frame_hashes"], load(dir + "/replay/stats.json")["frame_hashes"]);
}

}  // namespace
}  // namespace vergence::test
