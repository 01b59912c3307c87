// examples/hello, a user's application built against the installed Vergence (tests/install/),
// run as its user would run it: its frames show its scene where its numbers put it, its
// scripted drag turns the cube, its button toggles mono, and a session of it recorded now
// replays with the same outputs.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>

#include "runtime/render/image.h"
#include "tests/support/process.h"

namespace vergence::test {
namespace {

using nlohmann::json;

const std::string kHello = HELLO_BIN;  // built by the hello_build test
std::string example(const std::string& file) { return source_dir() + "/examples/hello/" + file; }

json stats(const std::string& dir) {
    std::ifstream in(dir + "/stats.json");
    return json::parse(in);
}

json run_hello(const std::string& dir, std::vector<std::string> args) {
    std::vector<std::string> argv = {kHello, "--headless", "--out", dir};
    argv.insert(argv.end(), args.begin(), args.end());
    const auto r = run_process(argv);
    EXPECT_EQ(r.exit_code, 0) << r.err;
    return stats(dir);
}

// The numbers of hello.cpp and of the run's default rig: 10 world units per tracking metre;
// a screen 0.6 m wide with the eye image's aspect, centred on the tracking origin in the plane
// z = 0. A point in that plane is drawn at the same pixel by every eye (zero parallax).
struct Pixel {
    int x, y;
};
Pixel on_screen_plane(double world_x, double world_y, int width, int height) {
    const double w = 0.6, h = w * height / width;
    const double x = world_x / 10.0, y = world_y / 10.0;
    return {static_cast<int>(std::floor((x + w / 2) / w * width)),
            static_cast<int>(std::floor((h / 2 - y) / h * height))};
}

TEST(HelloApp, DrawsItsCubeAndSphereWhereItsSceneNumbersPutThem) {
    const std::string dir = scratch_dir("hello_frames");
    const json s = run_hello(dir, {"--stereo", "left", "--size", "320x180", "--frames", "1", "--tracker", "sim:still"});
    EXPECT_EQ(s["scene"], "hello");
    auto img = runtime::read_png(dir + "/frame_00000.png");
    ASSERT_TRUE(img) << img.error().message;
    ASSERT_EQ(img->width, 320);
    ASSERT_EQ(img->height, 180);
    auto rgb = [&](Pixel p) {
        const std::uint8_t* q = img->pixel(p.x, p.y);
        return std::array<int, 3>{q[0], q[1], q[2]};
    };
    // The cube's centre (-1.2, -0.8, 0) and the sphere's (1.2, -0.7, 0), inside them: what is
    // seen there is their front surface, in their own colour (red 0.9, 0.15, 0.1; blue 0.15,
    // 0.35, 0.9), lit.
    const auto cube = rgb(on_screen_plane(-1.2, -0.8, 320, 180));
    EXPECT_GT(cube[0], 2 * cube[1]) << "cube pixel " << cube[0] << "," << cube[1] << "," << cube[2];
    EXPECT_GT(cube[0], 2 * cube[2]);
    const auto sphere = rgb(on_screen_plane(1.2, -0.7, 320, 180));
    EXPECT_GT(sphere[2], 2 * sphere[0]) << "sphere pixel " << sphere[0] << "," << sphere[1] << "," << sphere[2];
    EXPECT_GT(sphere[2], sphere[1]);
    // Between them, above the table (its top at y = -1.2) and clear of both: the background
    // (0.12, 0.13, 0.16, linear), written out sRGB-encoded (IEC 61966-2-1).
    auto srgb = [](double linear) { return 255 * (1.055 * std::pow(linear, 1 / 2.4) - 0.055); };
    const auto sky = rgb(on_screen_plane(0, 0.5, 320, 180));
    EXPECT_NEAR(sky[0], srgb(0.12), 1.5);
    EXPECT_NEAR(sky[1], srgb(0.13), 1.5);
    EXPECT_NEAR(sky[2], srgb(0.16), 1.5);
    // Just inside the table top (at y = -1.2), under the gap between the two: the eye sees the
    // top face there, wood (0.45, 0.32, 0.22), red over green over blue.
    const auto wood = rgb(on_screen_plane(0, -1.21, 320, 180));
    EXPECT_GT(wood[0], wood[1]) << "table pixel " << wood[0] << "," << wood[1] << "," << wood[2];
    EXPECT_GT(wood[1], wood[2]);
}

// tests/hand.tum points the hand at the cube and turns it 30 degrees about y between 0.5 and
// 1.0 s; tests/buttons.txt holds the left trigger from 0.5 to 1.25 s and presses a at 1.5 s.
TEST(HelloApp, AScriptedDragTurnsTheCubeAndItsButtonTogglesMono) {
    const std::string dir = scratch_dir("hello_drag");
    const json s = run_hello(
        dir, {"--hand", "sim:" + example("tests/hand.tum"), "--controller", "sim:" + example("tests/buttons.txt"),
              "--tracker", "sim:still", "--size", "64x36", "--frames", "180", "--no-frames"});
    const json& moved = s["interaction"]["moved"];
    ASSERT_TRUE(moved.contains("cube place")) << s["interaction"].dump();
    EXPECT_EQ(moved.size(), 1u);  // the sphere and the table stay
    // Rotate turns the object by the controller's own turn, about the object's origin: the
    // cube's place keeps its position and takes the hand's 30 degrees about y (w, x, y, z).
    const double half = 15.0 * M_PI / 180.0;
    const json& o = moved["cube place"]["orientation"];
    EXPECT_NEAR(o[0].get<double>(), std::cos(half), 1e-9);
    EXPECT_NEAR(o[1].get<double>(), 0, 1e-9);
    EXPECT_NEAR(o[2].get<double>(), std::sin(half), 1e-9);
    EXPECT_NEAR(o[3].get<double>(), 0, 1e-9);
    const json& p = moved["cube place"]["position"];
    EXPECT_NEAR(p[0].get<double>(), -1.2, 1e-9);
    EXPECT_NEAR(p[1].get<double>(), -0.8, 1e-9);
    EXPECT_NEAR(p[2].get<double>(), 0, 1e-9);
    const json& events = s["interaction"]["events"];
    ASSERT_EQ(events.size(), 2u);
    EXPECT_EQ(events[0]["kind"], "pick");
    EXPECT_EQ(events[0]["manipulation"], "rotate");
    EXPECT_EQ(events[0]["shape"], "cube");
    EXPECT_EQ(events[0]["pointer"], "hand");
    // Picked at the fixed step of 0.5 s and dropped at that of 1.25 s (120 steps a second).
    EXPECT_EQ(events[0]["step"], 60);
    EXPECT_EQ(events[1]["kind"], "drop");
    EXPECT_EQ(events[1]["step"], 150);
    // a pressed at 1.5 s: frames shown before it are anaglyph (the run's mode), those after
    // its slot opened mono (frame n opens at n / 90 s).
    for (const json& f : s["per_frame"]) {
        const double opens_s = f["index"].get<double>() / 90.0;
        if (opens_s < 1.5) {
            EXPECT_EQ(f["mode"], "anaglyph") << "frame " << f["index"];
        } else if (opens_s > 1.5 + 1 / 90.0) {
            EXPECT_EQ(f["mode"], "mono") << "frame " << f["index"];
        }
    }
}

// The user's workflow of examples/hello/README.md: record, write what the replay must give,
// replay with --check.
TEST(HelloApp, ASessionRecordedNowReplaysWithTheSameOutputs) {
    const std::string dir = scratch_dir("hello_session");
    const std::string session = dir + "/session", expected = dir + "/expected.json";
    auto r = run_process({kHello, "record", "--out", session, "--duration", "0.5", "--", "--controller",
                          "sim:" + example("tests/buttons.txt"), "--hand", "sim:" + example("tests/hand.tum"), "--size",
                          "64x36", "--no-frames", "--headless", "--out", dir + "/run"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    std::ifstream in(session + "/session.json");
    const json js = json::parse(in);
    ASSERT_FALSE(js["demo"].empty());
    EXPECT_EQ(js["demo"][0], "hello");  // the program's name starts the command it keeps
    r = run_process({kHello, "replay", session, "--max-speed", "--write-expected", expected, "--out", dir + "/one"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    r = run_process({kHello, "replay", session, "--max-speed", "--check", expected, "--out", dir + "/two"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NE(r.out.find("check: all 45 frames equal"), std::string::npos) << r.out;
    // The vergence executable does not take it for one of its demos.
    r = run_process({vergence_binary(), "replay", session});
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_NE(r.err.find("recorded by 'hello'"), std::string::npos) << r.err;
}

// hello's own flag (Application::add_options): checked by the application, kept in the session
// its recording writes, and parsed again by replay, which then draws what the recording drew.
TEST(HelloApp, ItsOwnFlagIsCheckedRecordedAndReplayed) {
    const std::string dir = scratch_dir("hello_flag");
    auto r = run_process({kHello, "--headless", "--spin", "0.1", "--frames", "1", "--out", dir + "/refused"});
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_NE(r.err.find("hello: error: --spin 0.100000: expected 0.5 to 3600 seconds"), std::string::npos) << r.err;
    const std::vector<std::string> flags = {"--spin", "2", "--size", "64x36", "--no-frames", "--headless"};
    std::vector<std::string> argv = {kHello, "record", "--out", dir + "/session", "--duration", "0.5", "--"};
    argv.insert(argv.end(), flags.begin(), flags.end());
    argv.insert(argv.end(), {"--out", dir + "/recorded"});
    r = run_process(argv);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    std::ifstream in(dir + "/session/session.json");
    const json words = json::parse(in)["demo"];
    ASSERT_GE(words.size(), 3u);
    EXPECT_EQ(words[1], "--spin");
    EXPECT_EQ(words[2], "2");
    r = run_process({kHello, "replay", dir + "/session", "--max-speed", "--out", dir + "/replayed"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const json recorded = stats(dir + "/recorded")["frame_hashes"], replayed = stats(dir + "/replayed")["frame_hashes"];
    ASSERT_EQ(recorded.size(), 45u);
    EXPECT_EQ(recorded, replayed);
    // The default spin (8 s a turn) draws other frames once the cube has turned.
    const json plain = run_hello(dir + "/plain", {"--size", "64x36", "--no-frames", "--frames", "45"})["frame_hashes"];
    EXPECT_NE(plain[44], recorded[44]);
}

// The same program on a wall of two screens (the desk's screen cut in halves, one per node),
// on one machine and as a cluster of two ranks under mpirun: each half's frames are the same
// both ways, and both ranks' scripted drag turned the cube alike.
TEST(HelloApp, RunsOnAWallOfTwoScreensOnOneMachineAndOnACluster) {
    const std::string dir = scratch_dir("hello_wall");
    const std::string wall = dir + "/wall.json";
    std::ofstream(wall) << R"({"screens": [
        {"name": "left", "lower_left": [-0.3, -0.17, 0], "lower_right": [0, -0.17, 0], "upper_left": [-0.3, 0.17, 0],
         "size": [60, 68], "mode": "anaglyph", "node": 0},
        {"name": "right", "lower_left": [0, -0.17, 0], "lower_right": [0.3, -0.17, 0], "upper_left": [0, 0.17, 0],
         "size": [60, 68], "mode": "anaglyph", "node": 1}], "head": [0, 0, 0.65]})";
    const std::vector<std::string> args = {"--display",    wall,
                                           "--hand",       "sim:" + example("tests/hand.tum"),
                                           "--controller", "sim:" + example("tests/buttons.txt"),
                                           "--frames",     "120",
                                           "--headless"};
    std::vector<std::string> one = {kHello, "--out", dir + "/one"};
    one.insert(one.end(), args.begin(), args.end());
    const auto a = run_process(one);
    ASSERT_EQ(a.exit_code, 0) << a.err;
    std::vector<std::string> cluster = {VERGENCE_MPIRUN, "--oversubscribe", "-n",    "2",
                                        kHello,          "--cluster",       "--out", dir + "/cluster"};
    cluster.insert(cluster.end(), args.begin(), args.end());
    const auto b = run_process(cluster, mpirun_env());
    ASSERT_EQ(b.exit_code, 0) << b.err;
    for (const char* screen : {"left", "right"}) {
        const json x = stats(dir + "/one/" + screen), y = stats(dir + "/cluster/" + screen);
        EXPECT_EQ(x["frame_hashes"], y["frame_hashes"]) << screen;
        ASSERT_TRUE(y["interaction"]["moved"].contains("cube place")) << screen << y["interaction"].dump();
        EXPECT_EQ(x["interaction"], y["interaction"]) << screen;
    }
}

}  // namespace
}  // namespace vergence::test
