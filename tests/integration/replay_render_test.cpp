// Replays that render less than the recording: at a smaller `replay --size` (its frame hashes
// checked at that size and refused at another), and `--render-every N`, which draws only
// frames 0, N, 2N, ... and runs everything else every frame. The reference for each is the
// every-frame replay at the same size, never the run under test.
#include <gtest/gtest.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "tests/support/process.h"

namespace vergence::test {
namespace {

using nlohmann::json;

constexpr const char* kUndrawn = "0000000000000000";

json load(const std::string& path) {
    std::ifstream in(path);
    return json::parse(in);
}

ProcessResult vergence(std::vector<std::string> args) {
    args.insert(args.begin(), vergence_binary());
    return run_process(args);
}

// A PNG's width and height from its IHDR chunk (big-endian, at bytes 16 and 20; PNG spec 11.2.2).
std::pair<int, int> png_size(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    unsigned char b[24] = {};
    in.read(reinterpret_cast<char*>(b), sizeof b);
    auto be = [&](int at) { return (b[at] << 24) | (b[at + 1] << 16) | (b[at + 2] << 8) | b[at + 3]; };
    return {be(16), be(20)};
}

class ReplayRender : public ::testing::Test {
protected:
    void SetUp() override {
        // One folder per test: ctest runs them in parallel.
        dir_ = scratch_dir(std::string("replay_render_") +
                           ::testing::UnitTest::GetInstance()->current_test_info()->name());
        // Without --no-frames, which a replay could not take back: these replays write PNGs.
        // The pad moves the viewer and presses button 3 (IPD +1 mm) and 1 (the next mode), so
        // the update has something to keep the same.
        const std::string pad = dir_ + "/pad.txt";
        std::ofstream(pad) << "0 axis y -0.5\n0.2 axis x 0.4\n0.3 press 1\n0.35 release 1\n0.5 press 3\n"
                              "0.55 release 3\n0.7 axis y 0\n";
        const auto r =
            vergence({"record", "--out", dir_ + "/session", "--duration", "1", "--", "demo", "helicopter",
                      "--controller", "sim:" + pad, "--size", "96x54", "--headless", "--out", dir_ + "/live"});
        ASSERT_EQ(r.exit_code, 0) << r.err;
    }
    ProcessResult replay(std::vector<std::string> args) const {
        args.insert(args.begin(), {"replay", dir_ + "/session", "--max-speed"});
        return vergence(args);
    }
    std::string dir_;
};

TEST_F(ReplayRender, ASmallReplayChecksItsHashesAtItsSizeAndRefusesAnother) {
    const auto w = replay({"--size", "32x18", "--write-expected", dir_ + "/small.json", "--out", dir_ + "/w"});
    ASSERT_EQ(w.exit_code, 0) << w.err;
    const json stats = load(dir_ + "/w/stats.json");
    EXPECT_EQ(stats["eye_size"], json({32, 18}));  // the typed --size, after the recorded 96x54
    EXPECT_EQ(stats["frame_size"], json({32, 18}));  // anaglyph: the frame is one eye's size
    EXPECT_EQ(png_size(dir_ + "/w/frame_00000.png"), std::make_pair(32, 18));
    const json small = load(dir_ + "/small.json");
    EXPECT_EQ(small["eye_size"], json({32, 18}));
    ASSERT_EQ(small["frames"].size(), 90u);  // 1 s at 90 Hz
    // A 32x18 frame is not the recorded run's 96x54 frame.
    EXPECT_NE(stats["frame_hashes"][0], load(dir_ + "/live/stats.json")["frame_hashes"][0]);

    const auto same = replay({"--size", "32x18", "--check", dir_ + "/small.json", "--no-frames", "--out", dir_ + "/c"});
    ASSERT_EQ(same.exit_code, 0) << same.err;
    EXPECT_NE(same.out.find("check: all 90 frames equal " + dir_ + "/small.json\n"), std::string::npos) << same.out;

    // At the recorded size and at another: refused before the run, in one line that names both
    // sizes and the one to replay at; no output folder is left.
    for (const std::string size : {"", "48x27"}) {
        std::vector<std::string> args = {"--check", dir_ + "/small.json", "--out", dir_ + "/other"};
        if (!size.empty()) args.insert(args.end(), {"--size", size});
        const auto r = replay(args);
        EXPECT_EQ(r.exit_code, 2) << size;
        ASSERT_EQ(lines(r.err).size(), 1u) << r.err;
        EXPECT_EQ(r.err, "vergence: error: --check: " + dir_ +
                             "/small.json: its frame hashes were drawn at 32x18 per eye and this run draws " +
                             (size.empty() ? "96x54" : size) +
                             "; hashes compare only at the size they were written at: replay with --size 32x18 (or "
                             "with --no-render, which checks all but the hashes)\n");
        EXPECT_FALSE(std::filesystem::exists(dir_ + "/other")) << size;
    }
    // Without pixels the size does not matter: everything else is checked.
    const auto bare = replay({"--no-render", "--check", dir_ + "/small.json", "--out", dir_ + "/bare"});
    ASSERT_EQ(bare.exit_code, 0) << bare.err;
    EXPECT_NE(bare.out.find("check: all 90 frames equal " + dir_ + "/small.json; no frame hashes"), std::string::npos)
        << bare.out;
}

TEST_F(ReplayRender, AFileWithoutItsSizeSaysSoWhenAHashDiffers) {
    // expected.json from before it kept its eye size: the difference is found at frame 0, and
    // the line says that hashes compare only at the size they were drawn at.
    ASSERT_EQ(replay({"--size", "32x18", "--no-frames", "--write-expected", dir_ + "/small.json", "--out", dir_ + "/w"})
                  .exit_code,
              0);
    json e = load(dir_ + "/small.json");
    e.erase("eye_size");
    std::ofstream(dir_ + "/old.json") << e.dump();
    const auto r = replay({"--check", dir_ + "/old.json", "--no-frames", "--out", dir_ + "/c"});
    EXPECT_EQ(r.exit_code, 1);
    ASSERT_FALSE(lines(r.err).empty());
    const std::string last = lines(r.err).back();
    EXPECT_NE(last.find("frame 0: frame hash "), std::string::npos) << last;
    EXPECT_NE(last.find("old.json does not say the eye size its hashes were drawn at; hashes compare only at that "
                        "size, and this run draws 96x54)"),
              std::string::npos)
        << last;
}

TEST_F(ReplayRender, RenderEveryFourDrawsFramesZeroFourEightAndRunsTheRestUnchanged) {
    const auto every = replay({"--size", "32x18", "--out", dir_ + "/every", "--write-expected", dir_ + "/every.json"});
    ASSERT_EQ(every.exit_code, 0) << every.err;
    const auto r4 = replay({"--size", "32x18", "--render-every", "4", "--out", dir_ + "/r4", "--write-expected",
                            dir_ + "/r4.json", "--check", dir_ + "/every.json"});
    ASSERT_EQ(r4.exit_code, 0) << r4.err;
    // Frames 0, 4, ..., 88 are drawn: 23 of the 90, the hashes both runs drew.
    EXPECT_NE(r4.out.find("check: all 90 frames equal " + dir_ + "/every.json; frame hashes at the 23 both runs drew"),
              std::string::npos)
        << r4.out;

    const json a = load(dir_ + "/every/stats.json"), b = load(dir_ + "/r4/stats.json");
    EXPECT_FALSE(a.contains("render_every"));
    EXPECT_EQ(b["render_every"], 4);
    ASSERT_EQ(a["frames"], 90);
    ASSERT_EQ(b["frames"], 90);
    EXPECT_EQ(b["fixed_steps"], a["fixed_steps"]);
    for (int i = 0; i < 90; ++i) {
        const json &fa = a["per_frame"][i], &fb = b["per_frame"][i];
        if (i % 4 == 0) {
            EXPECT_NE(b["frame_hashes"][i], kUndrawn) << i;
            EXPECT_EQ(b["frame_hashes"][i], a["frame_hashes"][i]) << i;  // the same pixels
            EXPECT_GT(fb["drawn"].get<int>(), 0) << i;
            EXPECT_TRUE(
                std::filesystem::exists(dir_ + "/r4/frame_000" + (i < 10 ? "0" : "") + std::to_string(i) + ".png"))
                << i;
        } else {
            EXPECT_EQ(b["frame_hashes"][i], kUndrawn) << i;
            EXPECT_EQ(fb["drawn"], 0) << i;
        }
        EXPECT_EQ(fb["hash"], b["frame_hashes"][i]) << i;
        // The update is the every-frame run's: the frame's time, its fixed steps, what the
        // controller did (the IPD, the mode) and the rig's parallax.
        for (const char* key :
             {"display_time_ns", "fixed_steps", "ipd_mm", "mode", "eye_separation_mm", "parallax_near_mm"})
            EXPECT_EQ(fb[key], fa[key]) << key << " at frame " << i;
    }
    // Only the drawn frames were written.
    int pngs = 0;
    for (const auto& f : std::filesystem::directory_iterator(dir_ + "/r4")) pngs += f.path().extension() == ".png";
    EXPECT_EQ(pngs, 23);
    EXPECT_FALSE(std::filesystem::exists(dir_ + "/r4/frame_00001.png"));

    // Its expected outputs hold every frame, hash 0 where it did not draw, and pass against an
    // every-frame replay the other way round too; the poses and channels are the every-frame file's.
    const json e4 = load(dir_ + "/r4.json"), e1 = load(dir_ + "/every.json");
    ASSERT_EQ(e4["frames"].size(), 90u);
    for (int i = 0; i < 90; ++i) {
        EXPECT_EQ(e4["frames"][i]["hash"], i % 4 == 0 ? e1["frames"][i]["hash"] : json(kUndrawn)) << i;
        EXPECT_EQ(e4["frames"][i]["head"], e1["frames"][i]["head"]) << i;
        EXPECT_EQ(e4["frames"][i]["channels"], e1["frames"][i]["channels"]) << i;
    }
    const auto back = replay({"--size", "32x18", "--no-frames", "--check", dir_ + "/r4.json", "--out", dir_ + "/b"});
    ASSERT_EQ(back.exit_code, 0) << back.err;
    EXPECT_NE(back.out.find("frame hashes at the 23 both runs drew"), std::string::npos) << back.out;
}

// The trade: a drawn frame that differs is caught, one that --render-every skips is not.
TEST_F(ReplayRender, RenderEveryCatchesADrawnFrameThatDiffersAndNotASkippedOne) {
    ASSERT_EQ(
        replay({"--size", "32x18", "--no-frames", "--out", dir_ + "/every", "--write-expected", dir_ + "/every.json"})
            .exit_code,
        0);
    auto tampered = [&](int frame) {
        json e = load(dir_ + "/every.json");
        e["frames"][frame]["hash"] = "0123456789abcdef";
        const std::string path = dir_ + "/tampered" + std::to_string(frame) + ".json";
        std::ofstream(path) << e.dump();
        return replay({"--size", "32x18", "--render-every", "4", "--no-frames", "--check", path, "--out",
                       dir_ + "/r" + std::to_string(frame)});
    };
    const auto drawn = tampered(8);  // 8 = 2 x 4
    EXPECT_EQ(drawn.exit_code, 1);
    ASSERT_FALSE(lines(drawn.err).empty());
    EXPECT_NE(lines(drawn.err).back().find("frame 8: frame hash "), std::string::npos) << drawn.err;
    EXPECT_NE(lines(drawn.err).back().find(", expected 0123456789abcdef"), std::string::npos) << drawn.err;
    const auto skipped = tampered(9);
    EXPECT_EQ(skipped.exit_code, 0) << skipped.err;
}

// The demo takes it too: the drawn frames are the every-frame run's, the others hash 0.
TEST(RenderEvery, TheDemoDrawsEveryNthFrame) {
    const std::string dir = scratch_dir("render_every_demo");
    const std::vector<std::string> run = {"demo", "sparkler", "--headless", "--size", "32x18", "--frames", "10"};
    auto with = [&](std::vector<std::string> extra, const std::string& out) {
        std::vector<std::string> args = run;
        args.insert(args.end(), extra.begin(), extra.end());
        args.insert(args.end(), {"--out", dir + "/" + out});
        return vergence(args);
    };
    ASSERT_EQ(with({}, "every").exit_code, 0);
    const auto r = with({"--render-every", "3"}, "r3");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NE(r.out.find("drawn:  1 frame in 3 (frames 0, 3, 6, ...)"), std::string::npos) << r.out;
    // Frames 0, 3, 6 and 9 are written.
    EXPECT_NE(r.out.find("frames: " + dir + "/r3/frame_00000.png .. frame_00009.png (1 in 3)\n"), std::string::npos)
        << r.out;
    const json a = load(dir + "/every/stats.json"), b = load(dir + "/r3/stats.json");
    for (int i = 0; i < 10; ++i)
        EXPECT_EQ(b["frame_hashes"][i], i % 3 == 0 ? a["frame_hashes"][i] : json(kUndrawn)) << i;
    // --render-every 1 is every frame, and goes with anything.
    ASSERT_EQ(with({"--render-every", "1"}, "r1").exit_code, 0);
    EXPECT_EQ(load(dir + "/r1/stats.json")["frame_hashes"], a["frame_hashes"]);
    EXPECT_EQ(with({"--render-every", "1", "--no-render"}, "n1").exit_code, 0);
}

TEST(RenderEvery, RefusedWhereItMeansNothing) {
    const std::string dir = scratch_dir("render_every_refused");
    const std::vector<std::pair<std::vector<std::string>, std::string>> cases = {
        {{"--render-every", "4", "--no-render"},
         "--render-every 4 does not go with --no-render: nothing is drawn anyway (every frame's hash is 0)"},
        {{"--render-every", "2", "--xr"},
         "--render-every 2 does not go with --xr: a headset needs a frame drawn for "
         "every display period"},
        {{"--render-every", "0"}, "--render-every 0: out of range; expected a whole number from 1 to 1000000"},
        {{"--render-every", "1.5"},
         "--render-every 1.5: not a whole number; expected a whole number from 1 to 1000000"},
    };
    for (const auto& [flags, message] : cases) {
        std::vector<std::string> args = {"demo", "helicopter", "--headless", "--frames", "2", "--out", dir + "/out"};
        args.insert(args.end(), flags.begin(), flags.end());
        const auto r = vergence(args);
        EXPECT_EQ(r.exit_code, 2) << message;
        EXPECT_EQ(r.err, "vergence: error: " + message + "\n");
        EXPECT_FALSE(std::filesystem::exists(dir + "/out")) << message;
    }
}

}  // namespace
}  // namespace vergence::test
