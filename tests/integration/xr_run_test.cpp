// `vergence demo <scene> --xr` (and record and replay of it) against the test runtime
// (tests/support/xr_test_runtime.cpp) through the real Khronos loader: what stats.json says is
// what the runtime served, what each eye showed is what the swapchain got, the session's
// states run as the specification orders them whatever ends the run, the right controller
// grabs and feels a collision, a recording replays headless without any runtime to the same
// pixels, and what a headset decides (or a missing runtime) is one clear line with nothing
// written. Expected values come from the runtime's configuration and the specification.
#include <gtest/gtest.h>

#include <signal.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>

#include "runtime/render/image.h"
#include "tests/support/process.h"

namespace vergence::test {
namespace {

using nlohmann::json;
namespace fs = std::filesystem;

constexpr int kWidth = 96, kHeight = 80;
constexpr double kPeriodNs = 11111111;

json small_views() {
    return {{{"recommended_width", kWidth}, {"recommended_height", kHeight}},
            {{"recommended_width", kWidth}, {"recommended_height", kHeight}}};
}

// A run against the test runtime configured by `config` (small views unless it says).
struct XrRun {
    std::string dir;
    std::map<std::string, std::string> env;
    // A "haptics_log" is a file name in the run's folder.
    XrRun(const std::string& name, json config) : dir(scratch_dir(name)) {
        if (!config.contains("views")) config["views"] = small_views();
        if (config.contains("haptics_log"))
            config["haptics_log"] = dir + "/" + config["haptics_log"].get<std::string>();
        std::ofstream(dir + "/config.json") << config.dump();
        env = {{"XR_RUNTIME_JSON", VERGENCE_XR_TEST_RUNTIME_JSON},
               {"VERGENCE_XR_TEST_CONFIG", dir + "/config.json"},
               {"VERGENCE_XR_TEST_DUMP", dir}};
    }
    ProcessResult run(const std::vector<std::string>& args) const {
        std::vector<std::string> argv = {vergence_binary()};
        argv.insert(argv.end(), args.begin(), args.end());
        return run_process(argv, env);
    }
    json stats(const std::string& out) const { return json::parse(file_text(out + "/stats.json")); }
};

// What the runtime dumped of view `view` at frame `frame` ("W H\n" and RGBA, top row first).
std::string dumped(const std::string& dir, int frame, int view) {
    const std::string bytes =
        file_text(dir + "/frame_" + std::to_string(frame) + "_view_" + std::to_string(view) + ".rgba");
    const std::string header = std::to_string(kWidth) + " " + std::to_string(kHeight) + "\n";
    return bytes.rfind(header, 0) == 0 ? bytes.substr(header.size()) : std::string();
}

std::string png_rgba(const std::string& path) {
    auto image = runtime::read_png(path);
    if (!image) return {};
    return std::string(image->rgba.begin(), image->rgba.end());
}

std::string numbered(const std::string& stem, int i) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "_%05d.png", i);
    return stem + buf;
}

TEST(XrRun, StatsHoldWhatTheRuntimeServedAndEachEyeIsWhatItsSwapchainGot) {
    const double fov[2][4] = {{-0.9, 0.7, 0.8, -0.6}, {-0.7, 0.9, 0.8, -0.6}};
    const json config = {
        {"runtime_name", "Headset Runtime"},
        {"runtime_version", {2, 7, 1}},
        {"fov", {{fov[0][0], fov[0][1], fov[0][2], fov[0][3]}, {fov[1][0], fov[1][1], fov[1][2], fov[1][3]}}},
        {"ipd_m", 0.06},
        {"head", {{"position", {0.1, 1.5, 0.2}}, {"orientation", {0, 0, 0, 1}}}},
        {"head_motion", {{"velocity_m_s", {0.3, 0, 0}}}}};
    const XrRun xr("xr_run_stats", config);
    const std::string out = xr.dir + "/out";
    const ProcessResult r = xr.run({"demo", "helicopter", "--xr", "--frames", "4", "--save-eyes", "--out", out});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const json s = xr.stats(out);
    ASSERT_TRUE(s.contains("xr")) << s.dump();
    const json& x = s["xr"];
    EXPECT_EQ(x["runtime"], json({{"name", "Headset Runtime"}, {"version", "2.7.1"}}));
    EXPECT_EQ(x["frames_submitted"], 4);
    // The specification's lifecycle: begun at READY, frames until the exit asked for at the
    // run's end, STOPPING ended, then IDLE and EXITING.
    const std::vector<std::string> states = x["states"];
    const std::vector<std::string> want = {"idle",    "ready",        "synchronized", "visible", "focused",
                                           "visible", "synchronized", "stopping",     "idle",    "exiting"};
    EXPECT_EQ(states, want);
    // Each event is said once on stderr, in order: the states, and each controller's profile
    // (the runtime's default, khr/simple_controller) when it is bound.
    std::vector<std::string> said;
    for (const std::string& l : lines(r.err))
        if (l.find("OpenXR") != std::string::npos) said.push_back(l);
    // The profiles come with the first synced frame, once the session is focused.
    std::vector<std::string> expected_said;
    for (std::size_t i = 0; i < want.size(); ++i) {
        expected_said.push_back("vergence: OpenXR session " + want[i]);
        if (want[i] == "focused")
            for (const char* hand : {"left", "right"})
                expected_said.push_back(std::string("vergence: OpenXR ") + hand +
                                        " controller: /interaction_profiles/khr/simple_controller");
    }
    EXPECT_EQ(said, expected_said) << r.err;
    ASSERT_EQ(x["frames"].size(), 4u);
    const std::int64_t t0 = x["frames"][0]["predicted_display_time_ns"];
    for (std::size_t i = 0; i < 4; ++i) {
        const json& f = x["frames"][i];
        EXPECT_EQ(f["predicted_display_time_ns"].get<std::int64_t>(), t0 + static_cast<std::int64_t>(i * kPeriodNs));
        EXPECT_EQ(f["predicted_display_period_ns"], kPeriodNs);
        EXPECT_EQ(f["should_render"], true);
        ASSERT_EQ(f["views"].size(), 2u);
        // The head moves 0.3 m/s along x from t0; each eye is ipd/2 beside it, looking ahead.
        const double dx = 0.3 * static_cast<double>(i) * kPeriodNs * 1e-9;
        for (int e = 0; e < 2; ++e) {
            const json& v = f["views"][e];
            EXPECT_NEAR(v["position"][0].get<double>(), 0.1 + dx + (e == 0 ? -0.03 : 0.03), 1e-6);
            EXPECT_NEAR(v["position"][1].get<double>(), 1.5, 1e-6);
            EXPECT_NEAR(v["position"][2].get<double>(), 0.2, 1e-6);
            EXPECT_NEAR(v["orientation"][3].get<double>(), 1.0, 1e-6);
            const char* sides[] = {"left", "right", "up", "down"};
            for (int a = 0; a < 4; ++a)  // float, as XrFovf holds them
                EXPECT_EQ(v["fov"][sides[a]].get<double>(), static_cast<double>(static_cast<float>(fov[e][a])));
        }
    }
    // Each eye image written is what that eye's swapchain image held at xrEndFrame.
    for (int frame = 0; frame < 4; ++frame)
        for (int e = 0; e < 2; ++e) {
            const std::string got = png_rgba(out + "/" + numbered(e == 0 ? "left" : "right", frame));
            ASSERT_EQ(got.size(), std::size_t{kWidth} * kHeight * 4) << frame << " " << e;
            EXPECT_TRUE(got == dumped(xr.dir, frame, e)) << "frame " << frame << " eye " << e;
        }
    EXPECT_NE(dumped(xr.dir, 0, 0), dumped(xr.dir, 0, 1));
    EXPECT_EQ(s["frame_size"], json({2 * kWidth, kHeight}));
    EXPECT_EQ(s["eye_size"], json({kWidth, kHeight}));
}

TEST(XrRun, ARecordingReplaysHeadlessWithoutARuntimeToTheSamePixels) {
    // A yawing, moving head and the right controller's a button held at frames 3 to 6.
    const json config = {
        {"head", {{"position", {0, 1.6, 0}}, {"orientation", {0, 0, 0, 1}}}},
        {"head_motion", {{"velocity_m_s", {0.1, 0, -0.2}}, {"yaw_rate_rad_s", 0.6}}},
        {"interaction_profile", "/interaction_profiles/oculus/touch_controller"},
        {"inputs",
         {{{"path", "/user/hand/right/input/a/click"}, {"value", true}, {"from_frame", 3}, {"to_frame", 6}}}}};
    const XrRun xr("xr_run_replay", config);
    const std::string session = xr.dir + "/session", live = xr.dir + "/live", again = xr.dir + "/again";
    const ProcessResult rec = xr.run({"record", "--out", session, "--", "demo", "collision", "--xr", "--frames", "12",
                                      "--save-eyes", "--out", live});
    ASSERT_EQ(rec.exit_code, 0) << rec.err;
    for (const char* f : {"head.tum", "right.tum", "right-grip.tum", "left.tum", "left-grip.tum",
                          "right-controller.hid", "left-controller.hid", "xr-frames.tsv"})
        EXPECT_TRUE(fs::exists(session + "/" + f)) << f;
    // The a press reached the controller's stream as button 1 (its report's byte 9, bit 0).
    EXPECT_NE(file_text(session + "/right-controller.hid").find("E: "), std::string::npos);

    // No runtime at all: the replay must not need one.
    std::map<std::string, std::string> none = {{"XR_RUNTIME_JSON", xr.dir + "/no-such-runtime.json"}};
    const ProcessResult rep = run_process({vergence_binary(), "replay", session, "--save-eyes", "--out", again}, none);
    ASSERT_EQ(rep.exit_code, 0) << rep.err;
    const json a = xr.stats(live), b = xr.stats(again);
    EXPECT_EQ(a["frame_hashes"], b["frame_hashes"]);
    ASSERT_EQ(a["frame_hashes"].size(), 12u);
    for (int i = 0; i < 12; ++i)
        for (const char* stem : {"left", "right"}) {
            const std::string l = png_rgba(live + "/" + numbered(stem, i)),
                              g = png_rgba(again + "/" + numbered(stem, i));
            ASSERT_FALSE(l.empty());
            EXPECT_TRUE(l == g) << stem << " " << i;
        }
    // The replay's views are the recorded ones (the live run's also hold their wait-to-end
    // times), and it says no runtime ran.
    json live_frames = a["xr"]["frames"];
    for (json& f : live_frames) {
        EXPECT_GT(f["wait_to_end_ms"].get<double>(), 0.0);
        f.erase("wait_to_end_ms");
    }
    EXPECT_EQ(live_frames, b["xr"]["frames"]);
    EXPECT_TRUE(b["xr"]["runtime"].is_null());
    // The head turned: the last frame's eyes differ from the first's.
    EXPECT_FALSE(png_rgba(live + "/" + numbered("left", 0)) == png_rgba(live + "/" + numbered("left", 11)));
}

TEST(XrRun, SqueezeGrabsWhatTheRightControllerAimsAtAndItsCollisionIsFeltThere) {
    // The pick scene (10 units a metre, tracking = STAGE + (0, -1.6, 0.65) here): the cube's
    // centre at world (-1.5, -0.75, 0) is tracking (-0.15, -0.075, 0). The right aim sits at
    // tracking (0.1, -0.1, 0.4), yawed 32 degrees left (its -z towards the cube: tan = 0.25 /
    // 0.4), and sinks 0.1 m/s while squeezing: the grabbed cube meets the table 5 mm below.
    const double yaw = std::atan2(0.25, 0.4);
    const json hand = {
        {"grip", {{"position", {0.1, 1.5, -0.25}}, {"orientation", {0, std::sin(yaw / 2), 0, std::cos(yaw / 2)}}}},
        {"velocity_m_s", {0, -0.1, 0}}};
    const json config = {
        {"head", {{"position", {0, 1.6, 0}}, {"orientation", {0, 0, 0, 1}}}},
        {"interaction_profile", "/interaction_profiles/valve/index_controller"},
        {"hands", {{"right", hand}}},
        {"inputs",
         {{{"path", "/user/hand/right/input/squeeze/value"}, {"value", 0.9}, {"from_frame", 2}, {"to_frame", 30}}}},
        {"haptics_log", "haptics.log"}};
    const XrRun xr("xr_run_grab", config);
    const std::string out = xr.dir + "/out";
    const ProcessResult r = xr.run({"demo", "pick", "--xr", "--frames", "40", "--out", out});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const json s = xr.stats(out);
    ASSERT_TRUE(s.contains("interaction")) << r.out;
    const json& events = s["interaction"]["events"];
    ASSERT_GE(events.size(), 2u);
    EXPECT_EQ(events[0]["kind"], "pick");
    EXPECT_EQ(events[0]["manipulation"], "grab");
    EXPECT_EQ(events[0]["node"], "cube place");
    EXPECT_EQ(events[0]["pointer"], "hand");
    // Dragged down with the hand: lower than it stood, above where it started less than the
    // 28 frames' 31 mm of hand travel (3.1 units).
    const double y = s["interaction"]["moved"]["cube place"]["position"][1];
    EXPECT_LT(y, -0.75);
    EXPECT_GT(y, -0.75 - 3.2);
    // The cube's entry into the table pulsed the right hand: 50 ms at 0.8.
    const std::vector<std::string> pulses = lines(file_text(xr.dir + "/haptics.log"));
    ASSERT_FALSE(pulses.empty()) << "no haptic pulse";
    const json p = json::parse(pulses.front());
    EXPECT_EQ(p["subaction"], "/user/hand/right");
    EXPECT_EQ(p["binding"], "/user/hand/right/output/haptic");
    EXPECT_EQ(p["duration_ns"], 50000000);
    EXPECT_NEAR(p["amplitude"].get<double>(), 0.8, 1e-6);
}

TEST(XrRun, TheRuntimesExitAndALossEndTheRunAsItsEndWould) {
    for (const char* key : {"exit_after_frames", "loss_after_frames"}) {
        const XrRun xr(std::string("xr_run_") + key, {{key, 3}});
        const std::string out = xr.dir + "/out";
        const ProcessResult r = xr.run({"demo", "helicopter", "--xr", "--out", out});  // no --frames: until it ends
        ASSERT_EQ(r.exit_code, 0) << key << ": " << r.err;
        const json s = xr.stats(out);
        EXPECT_EQ(s["xr"]["frames_submitted"], 3) << key;
        const std::vector<std::string> states = s["xr"]["states"];
        EXPECT_EQ(states.back(), std::string(key) == "exit_after_frames" ? "exiting" : "loss_pending") << key;
    }
}

TEST(XrRun, SigintEndsTheSessionCleanly) {
    const XrRun xr("xr_run_sigint", json::object());
    const std::string out = xr.dir + "/out";
    BackgroundProcess p({vergence_binary(), "demo", "helicopter", "--xr", "--save-eyes", "--out", out}, xr.env);
    ASSERT_TRUE(p.started());
    // The output folder is made at the start; its frames once the run has begun.
    ASSERT_TRUE(wait_until([&] { return fs::exists(xr.dir + "/frame_3_view_1.rgba"); }, 120));
    p.signal(SIGINT);
    const ProcessResult r = p.wait();
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const json s = xr.stats(out);
    EXPECT_EQ(s["stopped_by"], "SIGINT");
    const std::vector<std::string> states = s["xr"]["states"];
    ASSERT_GE(states.size(), 3u);
    EXPECT_EQ(std::vector<std::string>(states.end() - 3, states.end()),
              (std::vector<std::string>{"stopping", "idle", "exiting"}));
}

TEST(XrRun, WhatAHeadsetDecidesIsRefusedWithTheReasonAndNothingWritten) {
    const XrRun xr("xr_run_refused", json::object());
    const std::string out = xr.dir + "/out";
    const std::vector<std::pair<std::vector<std::string>, std::string>> cases = {
        {{"--stereo", "anaglyph"}, "--stereo does not go with --xr: a headset shows each eye its own image"},
        {{"--screen", "0.6,0.4,0.7"}, "--screen does not go with --xr"},
        {{"--size", "320x200"}, "--size does not go with --xr: each eye renders at the runtime's recommended size"},
        {{"--ipd", "60"}, "--ipd does not go with --xr"},
        {{"--rate", "60"}, "--rate does not go with --xr: the runtime paces the frames"},
        {{"--tracker", "sim:still"}, "--tracker does not go with --xr"},
        {{"--clock", "virtual"}, "--clock does not go with --xr"},
        {{"--no-render"}, "--no-render does not go with --xr: a headset needs frames"},
        {{"--hand", "sim:hand.tum"}, "--hand does not go with --xr"},
    };
    for (const auto& [flags, said] : cases) {
        std::vector<std::string> args = {"demo", "helicopter", "--xr", "--out", out};
        args.insert(args.end(), flags.begin(), flags.end());
        const ProcessResult r = xr.run(args);
        EXPECT_EQ(r.exit_code, 2) << flags[0];
        EXPECT_NE(r.err.find(said), std::string::npos) << r.err;
        EXPECT_FALSE(fs::exists(out)) << flags[0];
    }
}

TEST(XrRun, NoRuntimeOrAFailingOneIsOneLineAndNothingWritten) {
    const XrRun failing("xr_run_failing", {{"fail_create_instance", true}});
    const std::string out = failing.dir + "/out";
    ProcessResult r = failing.run({"demo", "helicopter", "--xr", "--out", out});
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_EQ(lines(r.err).size(), 1u) << r.err;
    EXPECT_NE(r.err.find("xrCreateInstance"), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(out));

    // A runtime without the headless context's binding: which extension, and the way round.
    const XrRun no_egl("xr_run_no_egl", {{"extensions", {"XR_KHR_opengl_enable", "XR_KHR_convert_timespec_time"}}});
    r = no_egl.run({"demo", "helicopter", "--xr", "--headless", "--out", no_egl.dir + "/out"});
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_EQ(lines(r.err).size(), 1u) << r.err;
    EXPECT_NE(r.err.find("does not offer XR_MNDX_egl_enable"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("--window"), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(no_egl.dir + "/out"));

    std::map<std::string, std::string> env = {{"XR_RUNTIME_JSON", failing.dir + "/nothing-here.json"}};
    r = run_process({vergence_binary(), "demo", "helicopter", "--xr", "--out", out}, env);
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_EQ(lines(r.err).size(), 1u) << r.err;
    EXPECT_NE(r.err.find("XR_RUNTIME_JSON"), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(out));
}

}  // namespace
}  // namespace vergence::test
