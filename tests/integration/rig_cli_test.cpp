// `vergence rig --json` prints exactly the specified fields, with numbers that agree with
// three.js's StereoCamera (tests/reference/threejs_stereo.mjs) and with OpenXR's formula.
#include <gtest/gtest.h>

#include <cmath>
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

TEST(RigCli, TextOutputWithoutJson) {
    const auto r = run_process({vergence_binary(), "rig"});
    EXPECT_EQ(r.exit_code, 0);
    EXPECT_NE(r.out.find("left eye at"), std::string::npos);
    EXPECT_NE(r.out.find("right eye at"), std::string::npos);
}

}  // namespace
}  // namespace vergence::test
