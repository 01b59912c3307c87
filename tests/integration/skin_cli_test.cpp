// `vergence skin --json` against tests/reference/gltf_skin.py's skinning of the shared models
// (tests/data/gltf/*.clipN.tT.json, the glTF formulas in plain Python), within 1e-3.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <regex>

#include <nlohmann/json.hpp>

#include "tests/support/process.h"

namespace vergence::test {
namespace {

struct Case {
    std::string reference, model, clip, time;
};

std::vector<Case> cases() {
    // Clip indices as in the files: SimpleSkin's one unnamed clip; the Fox's Survey, Walk, Run.
    const std::map<std::string, std::vector<std::string>> clips{{"SimpleSkin", {""}}, {"Fox", {"Survey", "Walk", "Run"}}};
    std::vector<Case> out;
    const std::regex name(R"((SimpleSkin|Fox)\.clip(\d+)\.t([0-9.]+)\.json)");
    for (const auto& e : std::filesystem::directory_iterator(source_dir() + "/tests/data/gltf")) {
        std::smatch m;
        const std::string f = e.path().filename();
        if (!std::regex_match(f, m, name)) continue;
        out.push_back({f, m[1].str() == "Fox" ? "Fox.glb" : "SimpleSkin.gltf", clips.at(m[1].str()).at(std::stoul(m[2].str())), m[3].str()});
    }
    std::sort(out.begin(), out.end(), [](const Case& a, const Case& b) { return a.reference < b.reference; });
    return out;
}

TEST(SkinCli, MatchesTheIndependentReferenceWithin1e3) {
    const auto all = cases();
    ASSERT_GE(all.size(), 8u);
    for (const Case& c : all) {
        SCOPED_TRACE(c.reference);
        const std::string dir = source_dir() + "/tests/data/gltf/";
        std::vector<std::string> args{vergence_binary(), "skin", "--model", dir + c.model, "--time", c.time, "--json"};
        if (!c.clip.empty()) args.insert(args.end(), {"--clip", c.clip});
        const auto r = run_process(args);
        ASSERT_EQ(r.exit_code, 0) << r.err;
        const auto got = nlohmann::json::parse(r.out);
        std::ifstream in(dir + c.reference);
        const auto want = nlohmann::json::parse(in);
        ASSERT_EQ(got["meshes"].size(), want["meshes"].size());
        for (std::size_t m = 0; m < want["meshes"].size(); ++m) {
            const auto& g = got["meshes"][m];
            const auto& w = want["meshes"][m];
            EXPECT_EQ(g["name"], w["name"]);
            ASSERT_EQ(g["positions"].size(), w["positions"].size());
            ASSERT_EQ(g["normals"].size(), w["normals"].size());
            double worst = 0;
            for (std::size_t i = 0; i < w["positions"].size(); ++i)
                worst = std::max(worst, std::abs(g["positions"][i].get<double>() - w["positions"][i].get<double>()));
            for (std::size_t i = 0; i < w["normals"].size(); ++i)
                worst = std::max(worst, std::abs(g["normals"][i].get<double>() - w["normals"][i].get<double>()));
            EXPECT_LT(worst, 1e-3);
        }
    }
}

TEST(SkinCli, DqsRunsAndStaysCloseToLbsOnTheFox) {
    const std::string fox = source_dir() + "/tests/data/gltf/Fox.glb";
    const auto lbs = run_process({vergence_binary(), "skin", "--model", fox, "--clip", "Run", "--time", "0.3", "--json"});
    const auto dqs = run_process({vergence_binary(), "skin", "--model", fox, "--clip", "Run", "--time", "0.3", "--method", "dqs", "--json"});
    ASSERT_EQ(dqs.exit_code, 0) << dqs.err;
    const auto a = nlohmann::json::parse(lbs.out)["meshes"][0]["positions"], b = nlohmann::json::parse(dqs.out)["meshes"][0]["positions"];
    ASSERT_EQ(a.size(), b.size());
    double worst = 0, any = 0;
    for (std::size_t i = 0; i < a.size(); ++i) {
        const double d = std::abs(a[i].get<double>() - b[i].get<double>());
        worst = std::max(worst, d);
        any += d;
    }
    EXPECT_GT(any, 0);      // the methods differ where joints blend...
    EXPECT_LT(worst, 5.0);  // ...by a little on a fox about 150 units long
}

TEST(SkinCli, BadInputIsOneClearLine) {
    const std::string fox = source_dir() + "/tests/data/gltf/Fox.glb";
    auto r = run_process({vergence_binary(), "skin", "--model", fox, "--clip", "Dance", "--time", "0"});
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_EQ(r.err, "vergence: error: " + fox + ": no clip 'Dance'; the model has: Survey, Walk, Run\n");
    r = run_process({vergence_binary(), "skin", "--model", "/nonexistent.glb", "--time", "0"});
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_NE(r.err.find("/nonexistent.glb: cannot open"), std::string::npos) << r.err;
    r = run_process({vergence_binary(), "skin", "--model", fox, "--time", "0", "--method", "spline"});
    EXPECT_EQ(r.exit_code, 2);
}

}  // namespace
}  // namespace vergence::test
