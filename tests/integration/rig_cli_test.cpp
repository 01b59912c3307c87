// `vergence rig --json` prints exactly the specified fields, with numbers that agree with
// three.js's StereoCamera (tests/reference/threejs_stereo.mjs) and with OpenXR's formula.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <numbers>
#include <set>

#include <nlohmann/json.hpp>

#include "tests/support/process.h"

namespace vergence::test {
namespace {

using nlohmann::json;

json rig(const std::vector<std::string>& args) {
    std::vector<std::string> argv = {vergence_binary(), "rig", "--json"};
    argv.insert(argv.end(), args.begin(), args.end());
    const auto r = run_process(argv);
    EXPECT_EQ(r.exit_code, 0) << r.err;
    return json::parse(r.out);
}

std::set<std::string> keys(const json& j) {
    std::set<std::string> k;
    for (const auto& [key, _] : j.items()) k.insert(key);
    return k;
}

TEST(RigCli, FieldsAreExactlyTheSpecifiedOnes) {
    const json j = rig({});
    EXPECT_EQ(keys(j), (std::set<std::string>{"eyes"}));
    ASSERT_EQ(j["eyes"].size(), 2u);
    EXPECT_EQ(j["eyes"][0]["name"], "left");
    EXPECT_EQ(j["eyes"][1]["name"], "right");
    for (const auto& e : j["eyes"]) {
        EXPECT_EQ(keys(e), (std::set<std::string>{"name", "position", "view", "projection", "frustum"}));
        EXPECT_EQ(e["position"].size(), 3u);
        EXPECT_EQ(e["view"].size(), 16u);
        EXPECT_EQ(e["projection"].size(), 16u);
        EXPECT_EQ(keys(e["frustum"]), (std::set<std::string>{"left", "right", "bottom", "top", "near", "far"}));
    }
}

TEST(RigCli, DeskScreenMatchesThreeJs) {
    const json j = rig({"--screen", "0.6,0.3375,0.65", "--ipd", "63", "--near", "0.05", "--far", "100"});
    // three.js 0.160.0 StereoCamera, eyeSep 0.063, focus 0.65, fov 2 atan(0.16875 / 0.65).
    const double left_p[16] = {
        2.1666666666666665,   0, 0, 0, 0, 3.8518518518518512, 0, 0, 0.105, 0, -1.0010005002501250, -1, 0, 0,
        -0.10005002501250625, 0};
    const double left_v[16] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0.0315, 0, -0.65, 1};
    for (int i = 0; i < 16; ++i) {
        EXPECT_NEAR(j["eyes"][0]["projection"][i].get<double>(), left_p[i], 1e-12) << i;
        EXPECT_NEAR(j["eyes"][0]["view"][i].get<double>(), left_v[i], 1e-12) << i;
    }
    EXPECT_NEAR(j["eyes"][1]["projection"][8].get<double>(), -0.105, 1e-12);
    EXPECT_NEAR(j["eyes"][0]["position"][0].get<double>(), -0.0315, 1e-15);
    EXPECT_NEAR(j["eyes"][0]["position"][2].get<double>(), 0.65, 1e-15);
    // Frustum by hand: (-0.3 + 0.0315) * 0.05 / 0.65 and 0.16875 * 0.05 / 0.65.
    EXPECT_NEAR(j["eyes"][0]["frustum"]["left"].get<double>(), -0.2685 * 0.05 / 0.65, 1e-15);
    EXPECT_NEAR(j["eyes"][0]["frustum"]["top"].get<double>(), 0.16875 * 0.05 / 0.65, 1e-15);
    EXPECT_EQ(j["eyes"][0]["frustum"]["near"].get<double>(), 0.05);
    EXPECT_EQ(j["eyes"][0]["frustum"]["far"].get<double>(), 100.0);
}

TEST(RigCli, HeadAndConvergence) {
    // Head at (0.1, 0.05, 0.5), zero parallax at 0.4 m: the left eye (offset -0.0315) shifts
    // its window by o (1 - D/F) n / D = -0.0315 (1 - 1.25) 0.1 = +0.0007875.
    const json j = rig({"--head", "0.1,0.05,0.5", "--convergence", "0.4", "--near", "0.05"});
    const double n_over_d = 0.05 / 0.5;
    EXPECT_NEAR(j["eyes"][0]["frustum"]["left"].get<double>(), (-0.3 - 0.0685) * n_over_d + 0.0315 * 0.25 * n_over_d,
                1e-15);
    EXPECT_NEAR(j["eyes"][0]["frustum"]["bottom"].get<double>(), (-0.16875 - 0.05) * n_over_d, 1e-15);
}

TEST(RigCli, HmdFieldOfViewInDegrees) {
    const json j =
        rig({"--hmd", "--fov", "-50,40,45,-48", "--ipd", "64", "--head", "0,1.6,0", "--near", "0.1", "--far", "50"});
    auto rad = [](double d) { return d * std::numbers::pi / 180; };
    const double tl = std::tan(rad(-50)), tr = std::tan(rad(40)), tu = std::tan(rad(45)), td = std::tan(rad(-48));
    // xr_linear.h, OpenGL: column-major elements 0, 5, 8, 9, 10, 11, 14.
    const auto& p = j["eyes"][0]["projection"];
    EXPECT_NEAR(p[0].get<double>(), 2 / (tr - tl), 1e-12);
    EXPECT_NEAR(p[5].get<double>(), 2 / (tu - td), 1e-12);
    EXPECT_NEAR(p[8].get<double>(), (tr + tl) / (tr - tl), 1e-12);
    EXPECT_NEAR(p[9].get<double>(), (tu + td) / (tu - td), 1e-12);
    EXPECT_NEAR(p[10].get<double>(), -(50 + 0.1) / (50 - 0.1), 1e-12);
    EXPECT_NEAR(p[11].get<double>(), -1, 0);
    EXPECT_NEAR(p[14].get<double>(), -(50 * 0.2) / (50 - 0.1), 1e-12);
    EXPECT_NEAR(j["eyes"][0]["frustum"]["left"].get<double>(), 0.1 * tl, 1e-15);
    EXPECT_NEAR(j["eyes"][1]["position"][0].get<double>(), 0.032, 1e-15);
    EXPECT_NEAR(j["eyes"][1]["position"][1].get<double>(), 1.6, 1e-15);
}

std::string display(const std::string& name) { return source_dir() + "/examples/displays/" + name; }

TEST(RigCli, DisplayPrintsEveryScreensEyesByName) {
    const json j = rig({"--display", display("cave.json")});
    EXPECT_EQ(keys(j), (std::set<std::string>{"screens"}));
    ASSERT_EQ(j["screens"].size(), 4u);
    const char* names[] = {"front", "left", "right", "floor"};
    for (std::size_t i = 0; i < 4; ++i) {
        const json& s = j["screens"][i];
        EXPECT_EQ(keys(s), (std::set<std::string>{"name", "eyes"}));
        EXPECT_EQ(s["name"], names[i]);
        ASSERT_EQ(s["eyes"].size(), 2u);
        EXPECT_EQ(s["eyes"][0]["name"], "left");
        EXPECT_EQ(s["eyes"][1]["name"], "right");
        for (const auto& e : s["eyes"])
            EXPECT_EQ(keys(e), (std::set<std::string>{"name", "position", "view", "projection", "frustum"}));
        // The file's head, 1.7 m up in the middle; the eyes 63 mm apart along x.
        EXPECT_EQ(s["eyes"][0]["position"], json::array({-0.0315, 1.7, 0.0}));
        EXPECT_EQ(s["eyes"][1]["position"], json::array({0.0315, 1.7, 0.0}));
    }
    // The floor from 1.7 m: its window's bottom edge (z = 1.5 towards the viewer) is 1.5 n / 1.7.
    EXPECT_NEAR(j["screens"][3]["eyes"][0]["frustum"]["bottom"].get<double>(), -1.5 * 0.05 / 1.7, 1e-15);

    const json moved = rig({"--display", display("cave.json"), "--head", "0.5,1,0.25"});
    EXPECT_EQ(moved["screens"][2]["eyes"][1]["position"], json::array({0.5315, 1.0, 0.25}));
}

TEST(RigCli, DisplayScreensAreTheSingleScreenRigs) {
    // The desktop file is the default rig: the same corners and head, to the last bit.
    EXPECT_EQ(rig({"--display", display("desktop.json")})["screens"][0]["eyes"], rig({})["eyes"]);
    EXPECT_EQ(rig({"--display", display("desktop.json"), "--ipd", "70", "--convergence", "2", "--near",
                   "0.1"})["screens"][0]["eyes"],
              rig({"--ipd", "70", "--convergence", "2", "--near", "0.1"})["eyes"]);
    // The CAVE's front wall, 3 x 3 m with the head 0.2 m above its centre and 1.5 m away, is a
    // single 3 x 3 m screen from (0, 0.2, 1.5): the same frustum (the view moves by the offset).
    const json cave = rig({"--display", display("cave.json")})["screens"][0]["eyes"];
    const json one = rig({"--screen", "3,3,1.5", "--head", "0,0.2,1.5"})["eyes"];
    for (int e = 0; e < 2; ++e) {
        for (const char* side : {"left", "right", "bottom", "top", "near", "far"})
            EXPECT_NEAR(cave[e]["frustum"][side].get<double>(), one[e]["frustum"][side].get<double>(), 1e-15) << side;
        for (int i = 0; i < 16; ++i)
            EXPECT_NEAR(cave[e]["projection"][i].get<double>(), one[e]["projection"][i].get<double>(), 1e-12) << i;
    }
}

TEST(RigCli, BadDisplayFileIsOneLineAndStatusTwo) {
    const std::string path = scratch_dir("rig_bad_display") + "/room.json";
    std::ofstream(path) << R"({"screens": [{"name": "front", "lower_left": [0, 0, 0], "lower_right": [1, 0, 0],)"
                        << R"( "upper_left": [0.2, 1, 0], "size": [1920, 1080]}]})";
    const auto r = run_process({vergence_binary(), "rig", "--json", "--display", path});
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_EQ(r.out, "");
    ASSERT_EQ(lines(r.err).size(), 1u) << r.err;
    EXPECT_EQ(lines(r.err)[0], "vergence: error: --display " + path +
                                   ": screen \"front\": lower_left, lower_right and upper_left are not a "
                                   "rectangle's corners: its edges meet at 78.6901 degrees, upper_left 0.2 m off the "
                                   "perpendicular (rectangle_tolerance_m 0.001)");

    const auto both = run_process({vergence_binary(), "rig", "--display", display("cave.json"), "--screen", "1,1,1"});
    EXPECT_EQ(both.exit_code, 2);
    EXPECT_EQ(lines(both.err), std::vector<std::string>{"vergence: error: --display and --screen: the display file "
                                                        "gives the screens; give one or the other"});
    const auto behind = run_process({vergence_binary(), "rig", "--display", display("cave.json"), "--head", "0,1,-2"});
    EXPECT_EQ(behind.exit_code, 2);
    EXPECT_EQ(lines(behind.err),
              std::vector<std::string>{"vergence: error: --head: the head must be in front of every screen (at least "
                                       "0.001 m); it is -0.500000 m from screen \"front\" of " +
                                       display("cave.json")});
}

TEST(RigCli, TextOutputWithoutJson) {
    const auto r = run_process({vergence_binary(), "rig"});
    EXPECT_EQ(r.exit_code, 0);
    EXPECT_NE(r.out.find("left eye at"), std::string::npos);
    EXPECT_NE(r.out.find("right eye at"), std::string::npos);
}

}  // namespace
}  // namespace vergence::test
