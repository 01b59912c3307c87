// The window path for real, under Xvfb: a GLFW window renders the demo, its contents (read
// back from its default framebuffer) equal the headless frames of the same virtual time, and
// keys typed into it (X events from xdotool) change the IPD, the convergence and the mode,
// and mouse drags pick and move objects.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>

#include <glm/geometric.hpp>
#include <glm/vec3.hpp>
#include <nlohmann/json.hpp>

#include "runtime/render/image.h"
#include "tests/support/process.h"

namespace vergence::test {
namespace {

using nlohmann::json;

bool have(const char* tool) { return run_process({"sh", "-c", std::string("command -v ") + tool}).exit_code == 0; }

// Frames 0..n-1 of two folders: at most 2 levels in any channel on at most 0.5 % of the
// pixels (the same llvmpipe rasterizes both, through GLX in a window and EGL headless).
void expect_same_frames(const std::string& a_dir, const std::string& b_dir, int n) {
    for (int i = 0; i < n; ++i) {
        char name[32];
        std::snprintf(name, sizeof name, "/frame_%05d.png", i);
        auto a = runtime::read_png(a_dir + name);
        auto b = runtime::read_png(b_dir + name);
        ASSERT_TRUE(a && b) << a_dir << name << " or " << b_dir << name;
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
        EXPECT_LE(worst, 2) << b_dir << name;
        EXPECT_LE(differing, static_cast<long>(a->rgba.size() / 4 / 200)) << b_dir << name;
    }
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
    // Runs `vergence demo <scene> <args> --window --out <dir>` in real time under Xvfb:
    // xdotool finds its window ("Vergence: <scene>"), focuses it, runs `actions` (shell, the
    // window in $wid), then types Escape. Fills the run's stats.json into `stats` and
    // returns the process result.
    static ProcessResult drive(const std::string& scene, const std::string& args, const std::string& dir,
                               const std::string& actions, json& stats) {
        const std::string script = "\"$VERGENCE\" demo " + scene + " --window " + args + " --out " + dir +
                                   " & pid=$!\n"
                                   "wid=$(timeout 30 xdotool search --sync --onlyvisible --name 'Vergence: " +
                                   scene +
                                   "' | head -n 1)\n"
                                   "[ -n \"$wid\" ] || { echo 'no window'; kill $pid; exit 3; }\n"
                                   "xdotool windowfocus --sync \"$wid\" 2>/dev/null || true\n"
                                   "sleep 0.5\n" +
                                   actions +
                                   "\n"
                                   "sleep 0.3\n"
                                   "xdotool key --window \"$wid\" Escape\n"
                                   "wait $pid\n";
        const auto r = under_xvfb(script);
        if (r.exit_code == 0) {
            std::ifstream in(dir + "/stats.json");
            stats = json::parse(in);
        }
        return r;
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
    expect_same_frames(dir + "/headless", dir + "/window", 6);
}

TEST_F(Window, KeysChangeIpdConvergenceAndMode) {
    const std::string dir = scratch_dir("window_keys");
    // The demo runs in real time until Escape; xdotool finds its window and types into it:
    // ] ] ] (IPD +3 mm), - (convergence 10 % nearer), m (next output mode), f (next fog
    // mode), then Escape.
    json s;
    const auto r =
        drive("helicopter", "--tracker sim:still --size 320x180 --frames 3000", dir,
              "for k in bracketright bracketright bracketright minus m f; do xdotool key --window \"$wid\" $k; "
              "sleep 0.15; done",
              s);
    ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
    const auto& frames = s["per_frame"];
    ASSERT_GT(frames.size(), 2u);
    EXPECT_LT(frames.size(), 3000u) << "Escape did not stop the run";
    const auto& first = frames.front();
    const auto& last = frames.back();
    EXPECT_DOUBLE_EQ(first["ipd_mm"].get<double>(), 63.0);
    EXPECT_EQ(first["mode"], "anaglyph");
    EXPECT_NEAR(last["ipd_mm"].get<double>(), 66.0, 1e-9);
    EXPECT_EQ(last["mode"], "anaglyph-plain");
    EXPECT_EQ(first["fog"], "none");
    EXPECT_EQ(last["fog"], "linear");
    // From the screen (0.65 m away) 10 % nearer: 0.65 / 1.1.
    EXPECT_NEAR(first["convergence_m"].get<double>(), 0.65, 1e-9);
    EXPECT_NEAR(last["convergence_m"].get<double>(), 0.65 / 1.1, 1e-6);
}

// The mouse in a side-by-side window (640x180: each half shows the whole 0.6 x 0.3375 m
// screen), on the right half: a right drag translates the pick scene's cube, a left drag
// rotates it, a middle drag zooms it, each by what Java 3D's mapping and the geometry say.
// The head rests at (0, 0, 0.65) m; the scene has 10 world units per metre.
TEST_F(Window, MouseDragsTranslateRotateAndZoomInEveryHalf) {
    const std::string dir = scratch_dir("window_mouse");
    // The cube's front face centre, world (-1.5, -0.75, 0.4), is tracking (-0.15, -0.075,
    // 0.04): seen from the eye through the screen at pixel (74, 132) of an eye image, so
    // (394, 132) in the right half.
    json s;
    const auto r =
        drive("pick", "--stereo side-by-side --tracker sim:still --size 320x180 --frames 5000", dir,
              "m() { xdotool mousemove --window \"$wid\" $1 $2; sleep 0.2; }\n"
              "m 394 132; xdotool mousedown 3; sleep 0.2; m 414 132; m 434 132; xdotool mouseup 3; sleep 0.2\n"
              "xdotool mousedown 1; sleep 0.2; m 444 132; xdotool mouseup 1; sleep 0.2\n"
              "xdotool mousedown 2; sleep 0.2; m 444 157; xdotool mouseup 2",
              s);
    ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
    ASSERT_TRUE(s.contains("interaction")) << r.out;
    const json& ev = s["interaction"]["events"];
    ASSERT_EQ(ev.size(), 6u) << ev.dump();
    const char* order[] = {"translate", "rotate", "zoom"};
    for (int i = 0; i < 3; ++i) {
        EXPECT_EQ(ev[2 * i]["kind"], "pick");
        EXPECT_EQ(ev[2 * i]["manipulation"], order[i]);
        EXPECT_EQ(ev[2 * i]["node"], "cube place");
        EXPECT_EQ(ev[2 * i]["pointer"], "mouse");
        EXPECT_EQ(ev[2 * i + 1]["kind"], "drop");
    }
    // The mouse ray from the eye E = (0, 0, 6.5) (world) through pixel (x, y) of an eye
    // image: the screen point ((x + 0.5) / 320 * 6 - 3, 1.6875 - (y + 0.5) / 180 * 3.375, 0).
    auto dir_of = [](double x, double y) {
        const glm::dvec3 p((x + 0.5) / 320 * 6 - 3, 1.6875 - (y + 0.5) / 180 * 3.375, 0);
        return glm::normalize(p - glm::dvec3(0, 0, 6.5));
    };
    const glm::dvec3 eye(0, 0, 6.5);
    // Translate: the picked point P (on the face z = 0.4, under pixel 74) moves on the plane
    // through it facing the press ray, to where the ray through pixel 114 meets that plane.
    const glm::dvec3 d0 = dir_of(74, 132), d1 = dir_of(114, 132);
    const glm::dvec3 p0 = eye + d0 * ((0.4 - 6.5) / d0.z);
    const glm::dvec3 p1 = eye + d1 * (glm::dot(p0 - eye, d0) / glm::dot(d1, d0));
    glm::dvec3 cube = glm::dvec3(-1.5, -0.75, 0) + (p1 - p0);
    // Zoom: 25 pixels down, 25 * 0.04 = 1 world unit toward the eye along the press ray.
    cube -= dir_of(124, 132) * 1.0;
    const json& moved = s["interaction"]["moved"]["cube place"];
    for (int i = 0; i < 3; ++i) EXPECT_NEAR(moved["position"][i].get<double>(), cube[i], 1e-6) << i;
    // Rotate: 10 pixels right, 0.3 rad about the screen's up axis (world y): w = cos 0.15.
    EXPECT_NEAR(moved["orientation"][0].get<double>(), std::cos(0.15), 1e-9);
    EXPECT_NEAR(moved["orientation"][2].get<double>(), std::sin(0.15), 1e-9);
}

// A headset's run in a window (the test runtime through the real loader): the window mirrors
// it, the session is bound through the Xlib binding to the window's GLX context, which
// Debian's validation layer knows, so the whole frame loop runs under the layer and it must
// say nothing; Escape in the mirror ends the session as the specification orders; each eye
// image is what the runtime's swapchain image held.
TEST_F(Window, AHeadsetRunMirrorsUnderTheValidationLayerAndEscapeEndsTheSession) {
    const std::string dir = scratch_dir("window_xr");
    // A bound controller with its trigger held, so that the actions' calls run with an active
    // binding under the layer too.
    const json config = {{"views",
                          {{{"recommended_width", 96}, {"recommended_height", 80}},
                           {{"recommended_width", 96}, {"recommended_height", 80}}}},
                         {"interaction_profile", "/interaction_profiles/valve/index_controller"},
                         {"inputs", {{{"path", "/user/hand/right/input/trigger/value"}, {"value", 1.0}}}}};
    std::ofstream(dir + "/config.json") << config.dump();
    const std::string script =
        "export XR_RUNTIME_JSON='" VERGENCE_XR_TEST_RUNTIME_JSON "' VERGENCE_XR_TEST_CONFIG='" + dir +
        "/config.json' VERGENCE_XR_TEST_DUMP='" + dir +
        "' XR_ENABLE_API_LAYERS=XR_APILAYER_LUNARG_core_validation XR_CORE_VALIDATION_FILE_NAME='" + dir +
        "/validation.txt'\n"
        "\"$VERGENCE\" demo pick --xr --window --save-eyes --out " +
        dir +
        "/out & pid=$!\n"
        "wid=$(timeout 30 xdotool search --sync --onlyvisible --name 'Vergence: pick' | head -n 1)\n"
        "[ -n \"$wid\" ] || { echo 'no window'; kill $pid; exit 3; }\n"
        "sleep 1\n"
        "xdotool key --window \"$wid\" Escape\n"
        "wait $pid\n";
    const auto r = under_xvfb(script);
    ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
    EXPECT_NE(r.out.find("OpenXR: Vergence test runtime"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("GLFW window"), std::string::npos) << r.out;
    EXPECT_EQ(file_text(dir + "/validation.txt"), "") << "the validation layer said something";
    std::ifstream in(dir + "/out/stats.json");
    const json s = json::parse(in);
    const std::vector<std::string> states = s["xr"]["states"];
    ASSERT_GE(states.size(), 3u);
    EXPECT_EQ(std::vector<std::string>(states.end() - 3, states.end()),
              (std::vector<std::string>{"stopping", "idle", "exiting"}));
    ASSERT_GT(s["xr"]["frames"].size(), 2u);
    // Frame 1's left eye, as written, is what the runtime read from its swapchain image.
    auto eye = runtime::read_png(dir + "/out/left_00001.png");
    ASSERT_TRUE(eye);
    const std::string dumped = file_text(dir + "/frame_1_view_0.rgba");
    ASSERT_EQ(dumped.substr(0, 6), "96 80\n");
    EXPECT_TRUE(std::equal(eye->rgba.begin(), eye->rgba.end(), dumped.begin() + 6,
                           [](std::uint8_t a, char b) { return a == static_cast<std::uint8_t>(b); }));
}

TEST_F(Window, QuadBufferNeedsAStereoVisual) {
    // Xvfb offers no stereo visual: one clear line naming the other modes, exit 2.
    const auto r = under_xvfb("\"$VERGENCE\" demo helicopter --window --stereo quad-buffer --frames 2");
    EXPECT_EQ(r.exit_code, 2) << r.out << r.err;
    EXPECT_NE(r.err.find("quad-buffer stereo is not available"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("side-by-side"), std::string::npos) << r.err;
}

// A display file in windows: a window per screen, at the place the file gives it, titled by
// its screen, each showing (read back from its own back buffer) what the headless path draws
// of that screen at the same virtual time.
TEST_F(Window, ADisplayFileOpensAWindowPerScreenAtItsPlace) {
    const std::string dir = scratch_dir("window_display");
    const std::string room = dir + "/room.json";
    std::ofstream(room) << R"({"screens": [
        {"name": "front", "lower_left": [-1.5, 0, -1.5], "lower_right": [1.5, 0, -1.5], "upper_left": [-1.5, 3, -1.5],
         "size": [160, 160], "mode": "anaglyph", "position": [10, 20]},
        {"name": "floor", "lower_left": [-1.5, 0, 1.5], "lower_right": [1.5, 0, 1.5], "upper_left": [-1.5, 0, -1.5],
         "size": [120, 120], "mode": "side-by-side", "position": [400, 300]}], "head": [0.3, 1.6, 0.2]})";
    const std::string common = " demo helicopter --display " + room + " --frames 6 --clock virtual";
    const auto h = run_process({"sh", "-c", "\"$VERGENCE\"" + common + " --headless --out " + dir + "/headless"},
                               {{"VERGENCE", vergence_binary()}});
    ASSERT_EQ(h.exit_code, 0) << h.err;
    // In real time long enough for xdotool to find both windows; then the virtual-time frames.
    const auto w = under_xvfb(
        "\"$VERGENCE\" demo helicopter --display " + room + " --window --frames 100 --rate 30 --no-frames --out " +
        dir +
        "/live & pid=$!\n"
        "for s in front floor; do\n"
        "  wid=$(timeout 30 xdotool search --sync --onlyvisible --name \"Vergence: helicopter: $s\" | head -n 1)\n"
        "  echo \"$s $(xdotool getwindowgeometry \"$wid\" | tr '\\n' ' ')\"\n"
        "done\n"
        "wait $pid || exit 4\n"
        "\"$VERGENCE\"" +
        common + " --window --out " + dir + "/window");
    ASSERT_EQ(w.exit_code, 0) << w.out << w.err;
    EXPECT_NE(w.out.find("front Window"), std::string::npos) << w.out;
    EXPECT_NE(w.out.find("Position: 10,20"), std::string::npos) << w.out;
    EXPECT_NE(w.out.find("Geometry: 160x160"), std::string::npos) << w.out;
    EXPECT_NE(w.out.find("floor Window"), std::string::npos) << w.out;
    EXPECT_NE(w.out.find("Position: 400,300"), std::string::npos) << w.out;
    EXPECT_NE(w.out.find("Geometry: 240x120"), std::string::npos) << w.out;  // side by side: two eyes wide
    EXPECT_NE(w.out.find("GLFW window"), std::string::npos) << w.out;
    for (const char* screen : {"front", "floor"})
        expect_same_frames(dir + "/headless/" + screen, dir + "/window/" + screen, 6);
}

}  // namespace
}  // namespace vergence::test
