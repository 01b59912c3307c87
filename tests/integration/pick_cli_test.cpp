// `vergence pick`: the documented JSON, on a demo scene (the helicopter's ground and helipad,
// whose heights the scene sets) and a glTF model posed at a time.
#include <gtest/gtest.h>

#include <fstream>

#include <nlohmann/json.hpp>

#include "tests/support/process.h"

namespace vergence::test {
namespace {

TEST(PickCli, HelicopterGroundAndHelipadFromAbove) {
    // Away from the helicopter and trees: straight down at x = 2, z = 0 onto the helipad
    // (a 0.04 high cylinder of radius 2.9 centred 0.02 up, so its top at 0.04), then the
    // ground (a box 0.05 thick centred at -0.05, so its top at 0).
    const auto r = run_process({vergence_binary(), "pick", "helicopter", "--ray", "2,10,0,0,-1,0", "--all", "--json"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const auto j = nlohmann::ordered_json::parse(r.out);
    const std::vector<std::string> keys{"node", "distance", "point", "normal", "triangle"};
    ASSERT_GE(j["hits"].size(), 2u);
    for (const auto& h : j["hits"]) {
        std::vector<std::string> got;
        for (const auto& [k, v] : h.items()) got.push_back(k);
        EXPECT_EQ(got, keys);
    }
    const auto& pad = j["hits"][j["hits"].size() - 2];
    const auto& ground = j["hits"].back();
    EXPECT_EQ(pad["node"], "helipad");
    EXPECT_NEAR(pad["distance"].get<double>(), 10 - 0.04, 1e-5);
    EXPECT_EQ(ground["node"], "ground");
    EXPECT_NEAR(ground["distance"].get<double>(), 10.0, 1e-5);
    EXPECT_NEAR(ground["normal"][1].get<double>(), 1.0, 1e-9);
    EXPECT_NEAR(ground["point"][0].get<double>(), 2.0, 1e-9);
    // Without --all: the nearest only.
    const auto one = nlohmann::ordered_json::parse(
        run_process({vergence_binary(), "pick", "helicopter", "--ray", "2,10,0,0,-1,0", "--json"}).out);
    ASSERT_EQ(one["hits"].size(), 1u);
    EXPECT_EQ(one["hits"][0], j["hits"][0]);
}

TEST(PickCli, AGltfModelAtATime) {
    const std::string model = source_dir() + "/tests/data/gltf/SimpleSkin.gltf";
    const auto r = run_process(
        {vergence_binary(), "pick", "--model", model, "--time", "1.25", "--ray", "0.1,1.2,3,0,0,-1", "--json"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const auto j = nlohmann::json::parse(r.out);
    ASSERT_EQ(j["hits"].size(), 1u);
    EXPECT_EQ(j["hits"][0]["node"], "mesh 0");
    EXPECT_NEAR(j["hits"][0]["point"][2].get<double>(), 0.0, 1e-6);  // the model lies in z = 0
    EXPECT_NEAR(j["hits"][0]["distance"].get<double>(), 3.0, 1e-6);
    // From behind, its single-sided faces are not hit.
    const auto back = nlohmann::json::parse(run_process({vergence_binary(), "pick", "--model", model, "--time", "1.25",
                                                         "--ray", "0.1,1.2,-3,0,0,1", "--json"})
                                                .out);
    EXPECT_TRUE(back["hits"].empty());
    const auto both = nlohmann::json::parse(run_process({vergence_binary(), "pick", "--model", model, "--time", "1.25",
                                                         "--ray", "0.1,1.2,-3,0,0,1", "--both-sides", "--json"})
                                                .out);
    EXPECT_EQ(both["hits"].size(), 1u);
}

// Issue 7: a time before a clip's first key poses it at that key (SimpleSkin's is at 0 s), so
// --time -1 hits what --time 0 hits; a demo scene takes a time before its start too.
TEST(PickCli, ATimeBeforeTheFirstKeyIsTheFirstKeysPose) {
    const std::string model = source_dir() + "/tests/data/gltf/SimpleSkin.gltf";
    auto pick = [&](const std::vector<std::string>& what, const char* t, const char* ray) {
        std::vector<std::string> args{vergence_binary(), "pick"};
        args.insert(args.end(), what.begin(), what.end());
        args.insert(args.end(), {"--time", t, "--ray", ray, "--json"});
        return run_process(args);
    };
    const auto at0 = pick({"--model", model}, "0", "0.1,1.2,3,0,0,-1");
    ASSERT_EQ(at0.exit_code, 0) << at0.err;
    const auto j = nlohmann::json::parse(at0.out);
    ASSERT_EQ(j["hits"].size(), 1u);
    EXPECT_NEAR(j["hits"][0]["distance"].get<double>(), 3.0, 1e-6);  // the model lies in z = 0
    const auto before = pick({"--model", model}, "-1", "0.1,1.2,3,0,0,-1");
    ASSERT_EQ(before.exit_code, 0) << before.err;
    EXPECT_EQ(before.out, at0.out);
    const auto scene = pick({"helicopter"}, "-1", "2,10,0,0,-1,0");
    EXPECT_EQ(scene.exit_code, 0) << scene.err;
}

TEST(PickCli, BadInputIsOneClearLine) {
    auto r = run_process({vergence_binary(), "pick", "helicopter", "--ray", "1,2,3"});
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_NE(r.err.find("--ray"), std::string::npos) << r.err;
    r = run_process({vergence_binary(), "pick", "--ray", "0,0,0,0,0,-1"});
    EXPECT_EQ(r.exit_code, 2);
    r = run_process({vergence_binary(), "pick", "helicopter", "--ray", "0,0,0,0,0,0"});
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_NE(r.err.find("must not be zero"), std::string::npos);
}

// A direction is scaled by its largest component before it is normalized: 1e300 overflowed
// the length to infinity (a zero direction, no hit) and 1e-300 underflowed it to zero (an
// error). Both are the ray straight down onto the helipad.
TEST(PickCli, HugeAndTinyDirectionsAreTheSameRay) {
    const auto want = nlohmann::json::parse(
        run_process({vergence_binary(), "pick", "helicopter", "--ray", "2,10,0,0,-1,0", "--json"}).out);
    ASSERT_EQ(want["hits"].size(), 1u);
    for (const char* ray : {"2,10,0,0,-1e300,0", "2,10,0,0,-1e-300,0"}) {
        SCOPED_TRACE(ray);
        const auto r = run_process({vergence_binary(), "pick", "helicopter", "--ray", ray, "--json"});
        ASSERT_EQ(r.exit_code, 0) << r.err;
        EXPECT_EQ(nlohmann::json::parse(r.out), want);
    }
}

TEST(PickCli, NumbersThatAreNotFiniteOrOutOfRangeAreErrors) {
    const std::string model = source_dir() + "/tests/data/gltf/SimpleSkin.gltf";
    for (const char* t : {"nan", "inf", "-1e300", "1e300"}) {
        SCOPED_TRACE(t);
        for (const std::vector<std::string>& what :
             {std::vector<std::string>{"helicopter"}, std::vector<std::string>{"--model", model}}) {
            std::vector<std::string> args{vergence_binary(), "pick"};
            args.insert(args.end(), what.begin(), what.end());
            args.insert(args.end(), {"--time", t, "--ray", "0,1,3,0,0,-1"});
            const auto r = run_process(args);
            EXPECT_EQ(r.exit_code, 2);
            EXPECT_EQ(r.err.rfind("vergence: error: --time " + std::string(t), 0), 0u) << r.err;
        }
    }
    for (const char* ray : {"nan,0,0,0,0,-1", "0,0,0,inf,0,-1", "1e39,0,0,0,0,-1", "0,0,0,0,0,0"}) {
        SCOPED_TRACE(ray);
        const auto r = run_process({vergence_binary(), "pick", "--model", model, "--ray", ray});
        EXPECT_EQ(r.exit_code, 2);
        EXPECT_EQ(r.err.rfind("vergence: error: --ray " + std::string(ray), 0), 0u) << r.err;
    }
}

TEST(PickCli, AModelThatCannotBeReadIsOneClearLine) {
    const std::string dir = scratch_dir("pick_model_paths");
    auto r = run_process({vergence_binary(), "pick", "--model", dir, "--ray", "0,1,3,0,0,-1"});
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_EQ(r.err, "vergence: error: cannot read " + dir + ": it is a directory, not a regular file\n");
    const std::string deep = dir + "/deep.gltf";
    std::ofstream(deep) << "{\"extras\": " << std::string(30000, '[') << std::string(30000, ']') << "}";
    r = run_process({vergence_binary(), "pick", "--model", deep, "--ray", "0,1,3,0,0,-1"});
    EXPECT_EQ(r.exit_code, 2);
    // The 257th level opens at the 256th '[' after the 11 characters before them.
    EXPECT_EQ(r.err, "vergence: error: " + deep + ":1:267: JSON nested deeper than 256 levels\n");
}

}  // namespace
}  // namespace vergence::test
