// Recording and replaying through the CLI: a session recorded from the demo replays bit for
// bit (frame hashes, head poses, channel values), the check catches a difference, pacing does
// not change the result, a recording killed with SIGKILL still loads, and the committed
// sessions in tests/replay pass their checks; a hand controller's picks and drags replay
// to the same events and transforms.
#include <gtest/gtest.h>

#include <unistd.h>

#include <signal.h>
#include <spawn.h>
#include <sys/stat.h>
#include <sys/wait.h>

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <thread>

#include <glm/geometric.hpp>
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
        dir_ = scratch_dir(std::string("record_replay_") +
                           ::testing::UnitTest::GetInstance()->current_test_info()->name());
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

    auto a = vergence({"replay", dir_ + "/session", "--max-speed", "--write-expected", dir_ + "/expected.json", "--out",
                       dir_ + "/replay_a"});
    ASSERT_EQ(a.exit_code, 0) << a.err;
    auto b = vergence(
        {"replay", dir_ + "/session", "--max-speed", "--check", dir_ + "/expected.json", "--out", dir_ + "/replay_b"});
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
    ASSERT_EQ(vergence({"replay", dir_ + "/session", "--max-speed", "--out", dir_ + "/fast", "--no-frames"}).exit_code,
              0);
    const auto t0 = std::chrono::steady_clock::now();
    ASSERT_EQ(
        vergence({"replay", dir_ + "/session", "--speed", "4", "--out", dir_ + "/paced", "--no-frames"}).exit_code, 0);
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

// A replay runs to the session's end at its own --rate: the frames whose display time,
// (n + 1) / rate, is at or before duration_s (docs/FORMATS.md). The fixture's session is 1 s
// (90 frames at 90 Hz, its command saying --frames 90): 180 frames at 180 Hz, 45 at 45 Hz, 33
// at 33.3 Hz (34 / 33.3 s is past 1 s). --frames given to replay bounds it. (It was cut at the
// recorded frame count: 90 frames, 0.5 s, at 180 Hz.)
TEST_F(RecordReplay, AReplayAtAnotherRateRunsTheRecordedDuration) {
    for (const auto& [rate, frames] : {std::pair<const char*, int>{"180", 180}, {"45", 45}, {"33.3", 33}, {"90", 90}}) {
        SCOPED_TRACE(rate);
        const std::string out = dir_ + "/rate_" + std::string(rate);
        const auto r =
            vergence({"replay", dir_ + "/session", "--max-speed", "--no-render", "--rate", rate, "--out", out});
        ASSERT_EQ(r.exit_code, 0) << r.err;
        const json stats = load(out + "/stats.json");
        EXPECT_EQ(stats["frames"], frames);
        EXPECT_LE(stats["per_frame"].back()["display_time_ns"].get<std::int64_t>(), 1'000'000'000);
    }
    const auto r = vergence({"replay", dir_ + "/session", "--max-speed", "--no-render", "--rate", "180", "--frames",
                             "50", "--out", dir_ + "/bounded"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(load(dir_ + "/bounded/stats.json")["frames"], 50);
}

// A recording without --frames in its command (the headless default, 180 frames = 2.0 s)
// replays 2.0 s too: 360 frames at 180 Hz.
TEST(RecordReplayRate, ASessionOfTheDefaultLengthReplaysItsDuration) {
    const std::string dir = scratch_dir("record_replay_rate");
    ASSERT_EQ(vergence({"record", "--out", dir + "/session", "--", "demo", "helicopter", "--headless", "--no-render",
                        "--out", dir + "/live"})
                  .exit_code,
              0);
    EXPECT_EQ(load(dir + "/session/session.json")["frames"], 180);
    const auto r = vergence({"replay", dir + "/session", "--max-speed", "--rate", "180", "--out", dir + "/replay"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(load(dir + "/replay/stats.json")["frames"], 360);
    // A session shorter than one frame at the replay's rate has nothing to show: an error that
    // says so (one frame at 90 Hz ends at 1/90 s; the first frame at 1 Hz is shown at 1 s).
    const auto one = vergence({"record", "--out", dir + "/one", "--", "demo", "helicopter", "--headless", "--no-render",
                               "--frames", "1", "--out", dir + "/live1"});
    ASSERT_EQ(one.exit_code, 0) << one.err;
    const auto slow = vergence({"replay", dir + "/one", "--max-speed", "--rate", "1", "--out", dir + "/slow"});
    EXPECT_EQ(slow.exit_code, 2);
    EXPECT_NE(
        slow.err.find("session.json: the session ends at 0.011111111 s, before the first frame at --rate 1 is shown"),
        std::string::npos)
        << slow.err;
    EXPECT_FALSE(std::filesystem::exists(dir + "/slow"));
}

TEST(RecordKill, AKilledRecordingLoadsWithAllCompleteRecords) {
    const std::string dir = scratch_dir("record_kill");
    const std::string script = script_file(dir);
    std::vector<std::string> args = {vergence_binary(), "record",       "--out", dir + "/session", "--duration",
                                     "10000",           "--",           "demo",  "helicopter",     "--controller",
                                     "sim:" + script,   "--size",       "32x18", "--no-frames",    "--headless",
                                     "--out",           dir + "/frames"};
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

// Every session folder under tests/replay replays and passes the check against its
// expected.json, found by listing the folder (a new session is checked without a new test).
std::vector<std::string> committed_sessions() {
    std::vector<std::string> out;
    for (const auto& e : std::filesystem::directory_iterator(source_dir() + "/tests/replay"))
        if (e.is_directory()) out.push_back(e.path().filename().string());
    std::sort(out.begin(), out.end());
    return out;
}

TEST(CommittedSessions, ThereAreSomeAndEachHasItsExpectedOutputs) {
    const auto names = committed_sessions();
    ASSERT_FALSE(names.empty());
    for (const std::string& n : names) {
        const std::string s = source_dir() + "/tests/replay/" + n;
        EXPECT_TRUE(std::filesystem::is_regular_file(s + "/session.json")) << n;
        EXPECT_TRUE(std::filesystem::is_regular_file(s + "/expected.json"))
            << n << ": a session without expected.json is not checked";
    }
}

class CommittedSession : public ::testing::TestWithParam<std::string> {};

TEST_P(CommittedSession, ReplaysAndPassesItsCheck) {
    const std::string s = source_dir() + "/tests/replay/" + GetParam();
    const std::size_t frames = load(s + "/expected.json")["frames"].size();
    const auto r = vergence({"replay", s, "--max-speed", "--check", s + "/expected.json", "--no-frames", "--out",
                             scratch_dir("committed_" + GetParam())});
    EXPECT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NE(r.out.find("check: all " + std::to_string(frames) + " frames equal"), std::string::npos) << r.out;
}

INSTANTIATE_TEST_SUITE_P(Replay, CommittedSession, ::testing::ValuesIn(committed_sessions()),
                         [](const ::testing::TestParamInfo<std::string>& i) {
                             std::string name = i.param;
                             for (char& c : name)
                                 if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
                             return name;
                         });

// tests/replay/controller-flight/expected.json was written by vergence itself: a guard
// against change, not a proof. These check a replay of the session against what does not
// come from the code: the wobble tracker's formula and the gamepad descriptor's quantisation.
class ControllerFlight : public ::testing::Test {
protected:
    // ctest runs each test of the suite as a process of its own, two at a time: each replays
    // into a folder of its own. A failed replay fails the test (a fatal failure here would only
    // skip it).
    static void SetUpTestSuite() {
        const std::string dir = scratch_dir("controller_flight_outputs_" + std::to_string(getpid()));
        const auto r = vergence({"replay", session(), "--max-speed", "--no-frames", "--write-expected",
                                 dir + "/outputs.json", "--out", dir + "/out"});
        if (r.exit_code != 0) {
            setup_error_ = new std::string("the replay failed: " + r.err);
            return;
        }
        outputs_ = new json(load(dir + "/outputs.json"));
    }
    void SetUp() override { ASSERT_EQ(setup_error_, nullptr) << *setup_error_; }
    static void TearDownTestSuite() {
        delete outputs_;
        outputs_ = nullptr;
        delete setup_error_;
        setup_error_ = nullptr;
    }
    static std::string session() { return source_dir() + "/tests/replay/controller-flight"; }
    static const json& frames() { return (*outputs_)["frames"]; }
    static json* outputs_;
    static std::string* setup_error_;
};
json* ControllerFlight::outputs_ = nullptr;
std::string* ControllerFlight::setup_error_ = nullptr;

// sims/devices/simulated_tracker.h: the wobble sways around the base, x = A sin(wt), y = A/2 sin(2wt),
// with yaw Y sin(wt) and pitch P sin(1.5wt), w = 2 pi f, orientation Ry(yaw) Rx(pitch); its
// defaults A = 0.02 m, f = 0.25 Hz, Y = 0.05 rad, P = 0.03 rad, base (0, 0, 0.65) (the
// default screen distance). Each frame's head is predicted at its display time t from the
// last 1 kHz sample, at most dt = 1/90 + 1/1000 s before t, with that sample's velocities:
// constant-velocity prediction is off by at most max|x''| dt^2 / 2 in position and
// max|w'| dt^2 / 2 in angle. A head a frame late, or frozen, is off by ~100 times that.
TEST_F(ControllerFlight, TheHeadFollowsTheWobbleFormulaAtEachDisplayTime) {
    const double A = 0.02, w = 2 * M_PI * 0.25, Y = 0.05, P = 0.03, dt = 1 / 90.0 + 1 / 1000.0;
    // |x''| = A w^2 sqrt(sin^2 + 4 sin^2(2.)) <= A w^2 sqrt(5); the body rate's derivative is
    // at most P (1.5w)^2 + Y w^2 + 2 (Y w)(1.5 P w) (each term of (p', y' cos p, -y' sin p)').
    const double position_bound = A * w * w * std::sqrt(5.0) * dt * dt / 2;
    const double angle_bound = (P * 2.25 * w * w + Y * w * w + 3 * Y * P * w * w) * dt * dt / 2;
    ASSERT_EQ(frames().size(), 113u);
    int late_would_pass = 0;
    for (const json& f : frames()) {
        const double t = f["display_time_ns"].get<double>() / 1e9;
        const std::int64_t n = f["index"].get<std::int64_t>();
        ASSERT_EQ(f["display_time_ns"].get<std::int64_t>(), std::llround((n + 1) * 1e9 / 90)) << n;
        ASSERT_EQ(f["head"]["origin"], "predicted") << n;
        const glm::dvec3 truth(A * std::sin(w * t), A / 2 * std::sin(2 * w * t), 0.65);
        const auto& p = f["head"]["position"];
        const glm::dvec3 got(p[0].get<double>(), p[1].get<double>(), p[2].get<double>());
        EXPECT_LE(glm::length(got - truth), position_bound) << "frame " << n;
        // The same check against the pose a frame earlier: a head one frame late.
        const double e = t - 1 / 90.0;
        late_would_pass +=
            glm::length(got - glm::dvec3(A * std::sin(w * e), A / 2 * std::sin(2 * w * e), 0.65)) <= position_bound;
        // Ry(a) Rx(b) = (cos a/2 cos b/2, cos a/2 sin b/2, sin a/2 cos b/2, -sin a/2 sin b/2), w first.
        const double a = Y * std::sin(w * t) / 2, b = P * std::sin(1.5 * w * t) / 2;
        const double q[4] = {std::cos(a) * std::cos(b), std::cos(a) * std::sin(b), std::sin(a) * std::cos(b),
                             -std::sin(a) * std::sin(b)};
        double dot = 0;
        for (int k = 0; k < 4; ++k) dot += q[k] * f["head"]["orientation"][k].get<double>();
        EXPECT_LE(2 * std::acos(std::min(1.0, std::abs(dot))), angle_bound) << "frame " << n;
    }
    // The bound means something: a head one frame late fails it in every frame.
    EXPECT_EQ(late_would_pass, 0);
}

// The gamepad's reports in controller.hid, decoded here from its descriptor's bytes, give
// each frame's channel values: the last report that arrived by the frame's start (n / 90 s),
// axes as 2 (raw - logical min) / (logical max - logical min) - 1 (docs/DEVICES.md: axes
// -1..1), the hat clockwise from north in eighths (hat y -1 is north), buttons 0 or 1.
TEST_F(ControllerFlight, ControllerChannelsAreTheDescriptorsQuantisation) {
    std::vector<std::vector<int>> reports;
    std::vector<std::int64_t> times_ns;
    std::vector<int> descriptor;
    for (const std::string& l : lines(file_text(session() + "/controller.hid"))) {
        std::istringstream in(l.substr(std::min<std::size_t>(3, l.size())));
        if (l.rfind("R: ", 0) == 0) {
            int count = 0;
            in >> std::dec >> count;
            for (int b; in >> std::hex >> b;) descriptor.push_back(b);
            ASSERT_EQ(descriptor.size(), static_cast<std::size_t>(count));
        } else if (l.rfind("E: ", 0) == 0) {
            long long s = 0, us = 0;
            char dot = 0;
            int count = 0;
            in >> s >> dot >> us >> count;
            times_ns.push_back(s * 1'000'000'000LL + us * 1000);
            reports.emplace_back();
            for (int b; in >> std::hex >> b;) reports.back().push_back(b);
            ASSERT_EQ(reports.back().size(), static_cast<std::size_t>(count));
        }
    }
    // 05 01 09 05 a1 01: Generic Desktop, Game Pad, Application collection;
    // 16 01 80: Logical Minimum, 2 bytes; 26 ff 7f: Logical Maximum, 2 bytes;
    // 75 10 95 04, usages 09 30 / 31 / 32 / 35 (X, Y, Z, Rz), 81 02: four 16-bit axes from bit 0;
    // 15 00 25 07 ... 75 04 95 01 09 39 81 42: the hat, 4 bits at byte 8 (0..7, null state);
    // 81 03: 4 bits of padding; 05 09 19 01 29 10 15 00 25 01 75 01 95 10 81 02: buttons 1-16
    // from byte 9. No report ID.
    const std::vector<int> expected_start = {0x05, 0x01, 0x09, 0x05, 0xa1, 0x01, 0x16, 0x01, 0x80, 0x26,
                                             0xff, 0x7f, 0x75, 0x10, 0x95, 0x04, 0x09, 0x30, 0x09, 0x31,
                                             0x09, 0x32, 0x09, 0x35, 0x81, 0x02, 0x15, 0x00, 0x25, 0x07};
    ASSERT_GE(descriptor.size(), expected_start.size());
    ASSERT_EQ(std::vector<int>(descriptor.begin(), descriptor.begin() + 30), expected_start);
    const auto int16 = [](int lo, int hi) { return static_cast<std::int16_t>(lo | hi << 8); };
    const double lmin = int16(descriptor[7], descriptor[8]), lmax = int16(descriptor[10], descriptor[11]);
    ASSERT_EQ(lmin, -32767);
    ASSERT_EQ(lmax, 32767);
    const int hat_max = descriptor[29];  // 25 07

    std::size_t checked_moving = 0;
    for (const json& f : frames()) {
        const std::int64_t n = f["index"].get<std::int64_t>();
        const std::int64_t start = std::llround(n * 1e9 / 90);
        std::size_t k = 0;
        while (k + 1 < times_ns.size() && times_ns[k + 1] <= start) ++k;
        ASSERT_LE(times_ns[k], start);
        const std::vector<int>& r = reports[k];
        const json& ch = f["channels"];
        const char* axes[4] = {"controller/x", "controller/y", "controller/z", "controller/rz"};
        for (int a = 0; a < 4; ++a) {
            const double u = (int16(r[2 * a], r[2 * a + 1]) - lmin) / (lmax - lmin);
            EXPECT_EQ(ch[axes[a]].get<double>(), 2 * u - 1) << "frame " << n << " " << axes[a];
            checked_moving += ch[axes[a]].get<double>() != 0;
        }
        const int hat = r[8] & 0x0f;
        const double angle = 2 * M_PI * hat / (hat_max + 1);
        const double hx = hat <= hat_max ? std::round(std::sin(angle)) : 0,
                     hy = hat <= hat_max ? -std::round(std::cos(angle)) : 0;
        EXPECT_EQ(ch["controller/hat x"].get<double>(), hx) << "frame " << n;
        EXPECT_EQ(ch["controller/hat y"].get<double>(), hy) << "frame " << n;
        const int buttons = r[9] | r[10] << 8;
        for (int b = 0; b < 16; ++b)
            EXPECT_EQ(ch["controller/button " + std::to_string(b + 1)].get<double>(), (buttons >> b) & 1)
                << "frame " << n << " button " << b + 1;
    }
    EXPECT_GT(checked_moving, 100u);  // the sticks moved through most of the flight
}

// --check and --write-expected are checked before the replay runs: a bad file fails at
// once with one line naming it, and the run leaves no output folder behind.
TEST(ReplayFiles, BadCheckAndExpectedFilesFailBeforeTheRun) {
    const std::string dir = scratch_dir("replay_files");
    const std::string session = source_dir() + "/tests/replay/controller-flight";
    auto replay = [&](const std::vector<std::string>& flags) {
        std::vector<std::string> args = {"replay", session, "--max-speed", "--no-frames", "--out", dir + "/out"};
        args.insert(args.end(), flags.begin(), flags.end());
        return vergence(args);
    };
    auto write = [&](const std::string& name, const std::string& text) {
        std::ofstream(dir + "/" + name) << text;
        return dir + "/" + name;
    };
    const json good = load(session + "/expected.json");
    json bad_hash = good, bad_number = good, out_of_order = good;
    bad_hash["frames"][3]["hash"] = "12zz";
    bad_number["frames"][5]["head"]["position"][1] = "0.1";
    out_of_order["frames"][2]["index"] = 7;
    const std::vector<std::pair<std::vector<std::string>, std::string>> cases = {
        {{"--check", dir}, "--check: cannot read " + dir + ": it is a directory, not a regular file"},
        {{"--check", dir + "/missing.json"},
         "--check: cannot read " + dir + "/missing.json: No such file or directory"},
        {{"--check", write("text.json", "}\n")}, "--check: " + dir + "/text.json:1:1: not valid JSON"},
        {{"--check", write("deep.json", std::string(50'000, '[') + std::string(50'000, ']'))},
         "--check: " + dir + "/deep.json:1:257: JSON nested deeper than 256 levels"},
        {{"--check", write("other.json", R"({"format": "vergence-session", "version": 1})")},
         "--check: " + dir + "/other.json: not an expected-outputs file (replay --write-expected writes one)"},
        {{"--check", write("hash.json", bad_hash.dump())},
         "--check: " + dir + "/hash.json: frame 3: \"hash\" is \"12zz\"; expected 16 hex digits"},
        {{"--check", write("number.json", bad_number.dump())},
         "--check: " + dir + "/number.json: frame 5: head: \"position\" is ["},
        {{"--check", write("order.json", out_of_order.dump())},
         "--check: " + dir + "/order.json: frame 2: its \"index\" is 7; frames are listed in order from 0"},
        {{"--write-expected", dir}, "--write-expected: " + dir + " is a directory; name a file to write"},
        {{"--write-expected", dir + "/no/such/folder/e.json"},
         "--write-expected: cannot write " + dir + "/no/such/folder/e.json: the folder " + dir +
             "/no/such/folder does not exist; create it first"},
        {{"--write-expected", "/proc/e.json"},
         "--write-expected: cannot write /proc/e.json: No such file or directory"},
    };
    for (const auto& [flags, message] : cases) {
        const auto r = replay(flags);
        EXPECT_EQ(r.exit_code, 2) << flags.back() << ": " << r.err;
        const auto l = lines(r.err);
        ASSERT_EQ(l.size(), 1u) << r.err;
        EXPECT_EQ(l[0].rfind("vergence: error: " + message, 0), 0u) << l[0];
        EXPECT_FALSE(std::filesystem::exists(dir + "/out")) << flags.back();
    }
    // The good file still passes.
    const auto ok = replay({"--check", session + "/expected.json"});
    EXPECT_EQ(ok.exit_code, 0) << ok.err;
    // A PATH.part that a killed run left is written over, not in the way (it was: "remove it").
    std::ofstream(dir + "/stale.json.part") << "{\"frames\": [";
    const auto stale = replay({"--write-expected", dir + "/stale.json"});
    EXPECT_EQ(stale.exit_code, 0) << stale.err;
    EXPECT_EQ(load(dir + "/stale.json")["frames"], good["frames"]);
    EXPECT_FALSE(std::filesystem::exists(dir + "/stale.json.part"));
}

// --write-expected at a FIFO, or with a FIFO where its .part goes, is an error before the run
// (writing there would wait for a reader at the end).
TEST(ReplayFiles, AnExpectedFileThatIsAFifoFailsBeforeTheRun) {
    const std::string dir = scratch_dir("replay_fifo");
    ASSERT_EQ(mkfifo((dir + "/fifo").c_str(), 0600), 0);
    ASSERT_EQ(mkfifo((dir + "/e.json.part").c_str(), 0600), 0);
    for (const auto& [path, message] :
         {std::pair<std::string, std::string>{dir + "/fifo", dir + "/fifo is a FIFO; name a file to write"},
          {dir + "/e.json",
           "cannot write " + dir + "/e.json: " + dir + "/e.json.part is a FIFO in the way; remove it"}}) {
        const auto r =
            run_process({"timeout", "60", vergence_binary(), "replay", source_dir() + "/tests/replay/controller-flight",
                         "--max-speed", "--no-frames", "--out", dir + "/out", "--write-expected", path});
        EXPECT_EQ(r.exit_code, 2) << r.err;
        EXPECT_EQ(r.err, "vergence: error: --write-expected: " + message + "\n");
        EXPECT_FALSE(std::filesystem::exists(dir + "/out"));
    }
}

// A recording whose run fails before its first frame takes back what it made: no session
// folder with a manifest of nothing, no output folder.
TEST(RecordFailure, ARunThatFailsBeforeItsFirstFrameLeavesNoFolders) {
    const std::string dir = scratch_dir("record_failure");
    const auto r =
        vergence({"record", "--out", dir + "/session", "--duration", "1", "--", "demo", "helicopter", "--size", "32x18",
                  "--headless", "--out", dir + "/live", "--audio", dir + "/no/such/folder/a.wav"});
    EXPECT_EQ(r.exit_code, 2) << r.err;
    EXPECT_NE(r.err.find("--audio"), std::string::npos) << r.err;
    EXPECT_FALSE(std::filesystem::exists(dir + "/session"));
    EXPECT_FALSE(std::filesystem::exists(dir + "/live"));
}

// The files of a folder, name -> bytes.
std::map<std::string, std::string> folder_files(const std::string& dir) {
    std::map<std::string, std::string> out;
    for (const auto& e : std::filesystem::directory_iterator(dir))
        out[e.path().filename().string()] = file_text(e.path().string());
    return out;
}

// A recording that fails before its first frame loses nothing of an earlier session in its
// folder: every check (options, paths, devices, the output folder, the GL context, the audio)
// comes before the earlier session is touched. (Its files were removed first, and the run's
// failure then took the folder.) A recording that runs replaces it: the earlier session's
// streams that the new one does not write go too.
TEST(RecordFailure, AnEarlierSessionSurvivesARunThatFails) {
    const std::string dir = scratch_dir("record_earlier");
    const std::string script = script_file(dir);
    const auto first =
        vergence({"record", "--out", dir + "/session", "--", "demo", "helicopter", "--controller", "sim:" + script,
                  "--headless", "--no-render", "--frames", "30", "--out", dir + "/live"});
    ASSERT_EQ(first.exit_code, 0) << first.err;
    const auto earlier = folder_files(dir + "/session");
    ASSERT_TRUE(earlier.contains("controller.hid"));
    const std::vector<std::string> record = {
        vergence_binary(), "record",   "--out", dir + "/session", "--",   "demo", "helicopter",
        "--headless",      "--frames", "10",    "--size",         "32x18"};
    auto with = [&](std::vector<std::string> flags) {
        std::vector<std::string> a = record;
        a.insert(a.end(), flags.begin(), flags.end());
        return a;
    };
    struct Failure {
        std::vector<std::string> argv;
        std::map<std::string, std::string> env;
        std::string says;
    };
    for (const Failure& f : std::vector<Failure>{
             {with({"--audio", dir + "/no/such/folder/a.wav", "--out", dir + "/o1"}), {}, "--audio"},
             {with({"--controller", "sim:" + dir + "/no-such-script", "--out", dir + "/o2"}), {}, "controller script"},
             {with({"--out", script}), {}, "output folder"},
             {with({"--out", dir + "/o3"}),
              {{"LIBGL_DRIVERS_PATH", "/nonexistent"}, {"__EGL_VENDOR_LIBRARY_DIRS", "/nonexistent"}},
              "OpenGL"}}) {
        SCOPED_TRACE(f.says);
        const auto r = run_process(f.argv, f.env);
        EXPECT_EQ(r.exit_code, 2) << r.err;
        EXPECT_NE(r.err.find(f.says), std::string::npos) << r.err;
        EXPECT_EQ(folder_files(dir + "/session"), earlier);
    }
    EXPECT_FALSE(std::filesystem::exists(dir + "/o1"));
    EXPECT_FALSE(std::filesystem::exists(dir + "/o3"));
    // A run that starts replaces it: a session without a controller now.
    const auto again = run_process(with({"--no-render", "--out", dir + "/o4"}));
    ASSERT_EQ(again.exit_code, 0) << again.err;
    const auto now = folder_files(dir + "/session");
    EXPECT_FALSE(now.contains("controller.hid"));
    EXPECT_TRUE(now.contains("head.tum"));
    EXPECT_EQ(load(dir + "/session/session.json")["frames"], 10);
    EXPECT_EQ(load(dir + "/session/session.json")["devices"].size(), 1u);
}

// A sidecar that disagrees with its poses is an error naming the file and line before the
// run, not a check failure at frame 0.
TEST(ReplayFiles, StreamsThatDisagreeAreAnErrorNamingTheFileAndLine) {
    const std::string dir = scratch_dir("replay_disagree");
    std::filesystem::copy(source_dir() + "/tests/replay/controller-flight", dir + "/s");
    const std::string v = dir + "/s/head.velocity";
    std::string text = file_text(v);
    // Drop the velocity lines after the first 100 (a sidecar shorter than its poses).
    std::size_t at = 0;
    for (int k = 0; k < 101; ++k) at = text.find('\n', at) + 1;  // the header and 100 lines
    std::ofstream(v, std::ios::trunc) << text.substr(0, at);
    auto r = vergence({"replay", dir + "/s", "--max-speed", "--no-frames", "--check",
                       source_dir() + "/tests/replay/controller-flight/expected.json", "--out", dir + "/out"});
    EXPECT_EQ(r.exit_code, 2) << r.err;
    EXPECT_NE(r.err.find("vergence: error: " + v + ":101: ends after 100 velocities, but " + dir +
                         "/s/head.tum has 1245 poses (pose 101 at " + dir + "/s/head.tum:102, 0.100000000 s has none)"),
              std::string::npos)
        << r.err;
    EXPECT_FALSE(std::filesystem::exists(dir + "/out"));
    // Empty.
    std::ofstream(v, std::ios::trunc) << "";
    r = vergence({"replay", dir + "/s", "--max-speed", "--no-frames", "--out", dir + "/out"});
    EXPECT_EQ(r.exit_code, 2) << r.err;
    EXPECT_NE(r.err.find(v + ": holds no velocities"), std::string::npos) << r.err;
}

// The example wheel and pedals (examples/can) drive the demo from a candump log; the
// recording carries the CAN stream, the description and the DBC, and replays pixel for pixel.
TEST(CanSession, TheExampleWheelDrivesTheDemoAndReplaysIdentically) {
    const std::string dir = scratch_dir("can_session"), ex = source_dir() + "/examples/can/";
    const auto rec = vergence({"record", "--out", dir + "/session", "--duration", "3", "--", "demo", "helicopter",
                               "--can", ex + "wheel.json", "--can-log", ex + "drive.log", "--size", "96x54",
                               "--no-frames", "--headless", "--out", dir + "/live"});
    ASSERT_EQ(rec.exit_code, 0) << rec.err;
    const json session = load(dir + "/session/session.json");
    ASSERT_EQ(session["devices"].size(), 2u);
    EXPECT_EQ(session["devices"][1]["kind"], "can");
    EXPECT_EQ(session["devices"][1]["interface"], "vcan0");
    EXPECT_EQ(session["devices"][1]["stream"], "controller.log");
    EXPECT_TRUE(std::ifstream(dir + "/session/wheel.dbc").good());
    EXPECT_EQ(load(dir + "/session/can-device.json")["dbc"], "wheel.dbc");

    const auto rp = vergence({"replay", dir + "/session", "--max-speed", "--write-expected", dir + "/expected.json",
                              "--out", dir + "/replay"});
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
    const auto still = vergence({"demo", "helicopter", "--frames", "270", "--size", "96x54", "--no-frames",
                                 "--headless", "--out", dir + "/still"});
    ASSERT_EQ(still.exit_code, 0) << still.err;
    EXPECT_NE(load(dir + "/still/stats.json")["frame_hashes"].back(), live["frame_hashes"].back());
    EXPECT_EQ(load(dir + "/still/stats.json")["frame_hashes"][0], live["frame_hashes"][0]);
}

TEST(CanSession, ACanLogNeedsItsDevice) {
    const auto r = vergence(
        {"demo", "helicopter", "--can-log", source_dir() + "/examples/can/drive.log", "--frames", "1", "--no-render"});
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

// A --hand trajectory cut short: its cut last line is dropped and a warning says so, as the
// other readers' warnings are said (the TUM reader's were not printed).
TEST(HandPath, ACutLastLineIsDroppedWithAWarning) {
    const std::string dir = scratch_dir("hand_cut");
    std::ofstream(dir + "/hand.tum") << "0 -0.1 0 0.4 0 0 0 1\n1 0.1 0 0.4 0 0 0 1\n2 0.2 0";
    const auto r = vergence({"demo", "pick", "--hand", "sim:" + dir + "/hand.tum", "--tracker", "sim:still", "--frames",
                             "2", "--no-render", "--headless", "--out", dir + "/out"});
    EXPECT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NE(r.err.find("vergence: warning: " + dir +
                         "/hand.tum:3: expected 8 numbers 't tx ty tz qx qy qz qw', got 3 "
                         "(the last line is cut short; it was dropped)"),
              std::string::npos)
        << r.err;
}

// The example hand controller (examples/interaction) picks, carries and drops in the pick
// scene; recorded, the session replays to the same events and the same final transforms,
// both worked out here from the example's keyframes and button times. The scene has 10
// world units per metre of tracking space; fixed steps are at 120 Hz, step k at k / 120 s.
TEST(PickSession, TheExampleHandGrabsDragsAndDropsTheSameOnReplay) {
    const std::string dir = scratch_dir("pick_session"), ex = source_dir() + "/examples/interaction/";
    const auto rec = vergence({"record",
                               "--out",
                               dir + "/session",
                               "--duration",
                               "6",
                               "--",
                               "demo",
                               "pick",
                               "--hand",
                               "sim:" + ex + "hand.tum",
                               "--controller",
                               "sim:" + ex + "buttons.txt",
                               "--tracker",
                               "sim:still",
                               "--size",
                               "96x54",
                               "--no-frames",
                               "--headless",
                               "--out",
                               dir + "/live"});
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
