// Single-pass stereo (both eyes drawn in one pass, each object instanced twice into a
// two-layer target) draws the same pixels as two passes, with half the draw calls: every demo
// scene in the stereo modes that need both eyes, against --two-pass, frame by frame. The
// shapes drawn and culled per eye are the same either way; a draw call of one pass serves both
// eyes, so the calls are the shapes both eyes see plus those only one sees.
#include <gtest/gtest.h>

#include <fstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "tests/support/process.h"

namespace vergence::test {
namespace {

using nlohmann::json;

json run_demo(const std::string& dir, std::vector<std::string> args) {
    std::vector<std::string> argv = {vergence_binary(), "demo"};
    argv.insert(argv.end(), args.begin(), args.end());
    for (const char* w : {"--headless", "--no-frames", "--size", "96x54", "--frames", "4", "--out"})
        argv.emplace_back(w);
    argv.push_back(dir);
    const auto r = run_process(argv);
    EXPECT_EQ(r.exit_code, 0) << r.err;
    std::ifstream in(dir + "/stats.json");
    return json::parse(in);
}

TEST(SinglePass, SamePixelsAsTwoPassesWithHalfTheDrawCalls) {
    const std::string ex = source_dir() + "/examples/interaction/";
    const std::vector<std::vector<std::string>> cases = {
        {"helicopter", "--tracker", "sim:wobble"},
        {"helicopter", "--tracker", "sim:wobble", "--stereo", "side-by-side"},
        {"helicopter", "--tracker", "sim:orbit", "--stereo", "row-interlaced"},
        {"landscape", "--fog", "exp2", "--stereo", "anaglyph-plain"},
        {"morph", "--stereo", "top-bottom"},
        {"skinned", "--tracker", "sim:wobble"},  // skinned on the GPU
        {"sparkler", "--particles", "2000"},  // blended particles, back to front
        {"lod", "--tracker", "sim:wobble"},
        {"gltf", "--model", source_dir() + "/tests/data/gltf/Fox.glb"},  // a texture
        {"pick", "--hand", "sim:" + ex + "hand.tum", "--controller", "sim:" + ex + "buttons.txt"},  // text, rays
    };
    int n = 0;
    for (const auto& c : cases) {
        const std::string name = c[0] + "_" + std::to_string(n++);
        std::vector<std::string> two = c;
        two.push_back("--two-pass");
        const json a = run_demo(scratch_dir("single_pass_" + name), c);
        const json b = run_demo(scratch_dir("two_pass_" + name), two);
        EXPECT_EQ(a["stereo_pass"], "single") << name;
        EXPECT_EQ(b["stereo_pass"], "two") << name;
        EXPECT_EQ(a["frame_hashes"], b["frame_hashes"]) << name;
        ASSERT_EQ(a["per_frame"].size(), b["per_frame"].size());
        for (std::size_t i = 0; i < a["per_frame"].size(); ++i) {
            const json &fa = a["per_frame"][i], &fb = b["per_frame"][i];
            EXPECT_EQ(fa["drawn"], fb["drawn"]) << name << " frame " << i;
            EXPECT_EQ(fa["culled"], fb["culled"]) << name << " frame " << i;
            EXPECT_EQ(fa["triangles"], fb["triangles"]) << name << " frame " << i;
            // Two passes: a call per shape per eye that sees it. One pass: a call per shape
            // either eye sees: at least half as many, at most as many as the shapes drawn.
            const int calls_two = fb["draw_calls"], calls_one = fa["draw_calls"], drawn = fb["drawn"];
            EXPECT_EQ(calls_two, drawn) << name;
            EXPECT_GE(2 * calls_one, calls_two) << name;
            EXPECT_LE(calls_one, calls_two) << name;
            EXPECT_GT(calls_two, 0) << name << " frame " << i;
        }
        // Most shapes are seen by both eyes: close to half the calls.
        const int one0 = a["per_frame"][0]["draw_calls"], two0 = b["per_frame"][0]["draw_calls"];
        EXPECT_LE(one0, two0 / 2 + two0 / 10 + 1) << name;
    }
}

TEST(SinglePass, OneEyeModesAreOnePassAnyway) {
    const json mono = run_demo(scratch_dir("single_pass_mono"), {"helicopter", "--stereo", "mono"});
    const json two = run_demo(scratch_dir("two_pass_mono"), {"helicopter", "--stereo", "mono", "--two-pass"});
    EXPECT_EQ(mono["frame_hashes"], two["frame_hashes"]);
    EXPECT_EQ(mono["per_frame"][0]["draw_calls"], two["per_frame"][0]["draw_calls"]);
    EXPECT_EQ(mono["per_frame"][0]["draw_calls"], mono["per_frame"][0]["drawn"]);
}

}  // namespace
}  // namespace vergence::test

namespace vergence::test {
namespace {

// The sparkler's sparks as instanced sprites draw what the quads built on the CPU drew, and
// send 32 bytes a spark each frame (its centre and size, its colour: two vec4) where the quads
// sent 4 vertices of 48 bytes (position, normal, colour, uv) and, when the count changed, 6
// indices of 4 bytes. Sparks per frame: the triangles drawn beside the stick's (the first
// frame's, before any spark) over 2 per spark and 2 eyes.
TEST(InstancedParticles, SamePixelsAndThirtyTwoBytesASpark) {
    const std::vector<std::string> sparkler = {"sparkler", "--particles", "3000", "--tracker", "sim:wobble"};
    std::vector<std::string> quads = sparkler;
    quads.push_back("--particle-quads");
    const json a = run_demo(scratch_dir("particles_sprites"), sparkler);
    const json b = run_demo(scratch_dir("particles_quads"), quads);
    EXPECT_EQ(a["frame_hashes"], b["frame_hashes"]);
    long previous = 0;
    const long stick = a["per_frame"][0]["triangles"].get<long>();
    for (std::size_t i = 0; i < a["per_frame"].size(); ++i) {
        const json &fa = a["per_frame"][i], &fb = b["per_frame"][i];
        ASSERT_EQ(fa["triangles"], fb["triangles"]);
        EXPECT_EQ(fa["drawn"], fb["drawn"]);
        const long sparks = (fa["triangles"].get<long>() - stick) / 4;
        // The first frame uploads the stick and the quad too.
        if (i > 0) {
            EXPECT_EQ(fa["upload_bytes"].get<long>(), 32 * sparks) << "frame " << i;
            EXPECT_EQ(fb["upload_bytes"].get<long>(), 192 * sparks + (sparks != previous ? 24 * sparks : 0))
                << "frame " << i;
        }
        previous = sparks;
    }
    EXPECT_GT(previous, 100);
}

}  // namespace
}  // namespace vergence::test
