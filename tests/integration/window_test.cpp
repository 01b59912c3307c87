// The window path for real, under Xvfb: a GLFW window renders the demo, its contents (read
// back from its default framebuffer) equal the headless frames of the same virtual time, and
// keys typed into it (X events from xdotool) change the IPD, the convergence and the mode.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>

#include "runtime/render/image.h"
#include "tests/support/process.h"

namespace vergence::test {
namespace {

using nlohmann::json;

bool have(const char* tool) {
    return run_process({"sh", "-c", std::string("command -v ") + tool}).exit_code == 0;
}

class Window : public ::testing::Test {
protected:
    void SetUp() override {
        for (const char* tool : {"xvfb-run", "xauth", "xdotool"})
            if (!have(tool)) GTEST_SKIP() << tool << " is not installed (bootstrap.sh installs it)";
    }
    static ProcessResult under_xvfb(const std::string& script) {
        return run_process({"xvfb-run", "-a", "-s", "-screen 0 1024x768x24", "sh", "-c", script},
                           {{"VERGENCE", vergence_binary()}});
    }
};

TEST_F(Window, ContentsEqualTheHeadlessFramesOfTheSameVirtualTime) {
    const std::string dir = scratch_dir("window_frames");
    const std::string common = " demo helicopter --size 320x180 --frames 6 --clock virtual --stereo anaglyph";
    const auto h = run_process({"sh", "-c", "\"$VERGENCE\"" + common + " --headless --out " + dir + "/headless"},
                               {{"VERGENCE", vergence_binary()}});
    ASSERT_EQ(h.exit_code, 0) << h.err;
    const auto w = under_xvfb("\"$VERGENCE\"" + common + " --window --out " + dir + "/window");
    ASSERT_EQ(w.exit_code, 0) << w.out << w.err;
    EXPECT_NE(w.out.find("GLFW window"), std::string::npos) << w.out;
    // Tolerance: at most 2 levels in any channel on at most 0.5 % of the pixels (the same
    // llvmpipe rasterizes both, through GLX in the window and EGL headless).
    for (int i = 0; i < 6; ++i) {
        char name[32];
        std::snprintf(name, sizeof name, "/frame_%05d.png", i);
        auto a = runtime::read_png(dir + "/headless" + name);
        auto b = runtime::read_png(dir + "/window" + name);
        ASSERT_TRUE(a && b);
        ASSERT_EQ(a->width, b->width);
        ASSERT_EQ(a->height, b->height);
        long differing = 0;
        int worst = 0;
        for (std::size_t k = 0; k < a->rgba.size(); k += 4)
            for (int c = 0; c < 3; ++c) {
                const int d = std::abs(a->rgba[k + c] - b->rgba[k + c]);
                worst = std::max(worst, d);
                differing += d > 0 && c == 0;
            }
        EXPECT_LE(worst, 2) << "frame " << i;
        EXPECT_LE(differing, static_cast<long>(a->rgba.size() / 4 / 200)) << "frame " << i;
    }
}

TEST_F(Window, KeysChangeIpdConvergenceAndMode) {
    const std::string dir = scratch_dir("window_keys");
    // The demo runs in real time until Escape; xdotool finds its window and types into it:
    // ] ] ] (IPD +3 mm), - (convergence 10 % nearer), m (next output mode), then Escape.
    const std::string script =
        "\"$VERGENCE\" demo helicopter --window --tracker sim:still --size 320x180 --frames 3000 --out " + dir +
        " & pid=$!\n"
        "wid=$(timeout 30 xdotool search --sync --onlyvisible --name 'Vergence: helicopter' | head -n 1)\n"
        "[ -n \"$wid\" ] || { echo 'no window'; kill $pid; exit 3; }\n"
        "xdotool windowfocus --sync \"$wid\" 2>/dev/null || true\n"
        "sleep 0.3\n"
        "for k in bracketright bracketright bracketright minus m; do xdotool key --window \"$wid\" $k; "
        "sleep 0.15; done\n"
        "sleep 0.3\n"
        "xdotool key --window \"$wid\" Escape\n"
        "wait $pid\n";
    const auto r = under_xvfb(script);
    ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
    std::ifstream in(dir + "/stats.json");
    const json s = json::parse(in);
    const auto& frames = s["per_frame"];
    ASSERT_GT(frames.size(), 2u);
    EXPECT_LT(frames.size(), 3000u) << "Escape did not stop the run";
    const auto& first = frames.front();
    const auto& last = frames.back();
    EXPECT_DOUBLE_EQ(first["ipd_mm"].get<double>(), 63.0);
    EXPECT_EQ(first["mode"], "anaglyph");
    EXPECT_NEAR(last["ipd_mm"].get<double>(), 66.0, 1e-9);
    EXPECT_EQ(last["mode"], "anaglyph-plain");
    // From the screen (0.65 m away) 10 % nearer: 0.65 / 1.1.
    EXPECT_NEAR(first["convergence_m"].get<double>(), 0.65, 1e-9);
    EXPECT_NEAR(last["convergence_m"].get<double>(), 0.65 / 1.1, 1e-6);
}

TEST_F(Window, QuadBufferNeedsAStereoVisual) {
    // Xvfb offers no stereo visual: one clear line naming the other modes, exit 2.
    const auto r = under_xvfb("\"$VERGENCE\" demo helicopter --window --stereo quad-buffer --frames 2");
    EXPECT_EQ(r.exit_code, 2) << r.out << r.err;
    EXPECT_NE(r.err.find("quad-buffer stereo is not available"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("side-by-side"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace vergence::test
