// The headless demo end to end through the CLI: the frames and stats it writes, determinism
// of its frame hashes, and the parallax budget's automatic mode.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <set>

#include <nlohmann/json.hpp>

#include "runtime/frame_stats.h"
#include "runtime/render/image.h"
#include "tests/support/process.h"

namespace vergence::test {
namespace {

using nlohmann::json;
namespace fs = std::filesystem;

json run_demo(const std::string& dir, std::vector<std::string> args,
              const std::map<std::string, std::string>& env = {}) {
    std::vector<std::string> argv = {vergence_binary(), "demo", "--headless", "--out", dir};
    argv.insert(argv.end(), args.begin(), args.end());
    const auto r = run_process(argv, env);
    EXPECT_EQ(r.exit_code, 0) << r.err;
    std::ifstream in(dir + "/stats.json");
    return json::parse(in);
}

TEST(DemoCli, WritesFramesAndStats) {
    const std::string dir = scratch_dir("demo_frames");
    const json s =
        run_demo(dir, {"helicopter", "--stereo", "side-by-side", "--size", "160x90", "--frames", "7", "--save-eyes"});
    for (int i = 0; i < 7; ++i) {
        char name[32];
        std::snprintf(name, sizeof name, "/frame_%05d.png", i);
        auto img = runtime::read_png(dir + name);
        ASSERT_TRUE(img) << img.error().message;
        EXPECT_EQ(img->width, 320);  // side by side: twice the eye width
        EXPECT_EQ(img->height, 90);
        std::snprintf(name, sizeof name, "/left_%05d.png", i);
        EXPECT_TRUE(fs::exists(dir + name));
        std::snprintf(name, sizeof name, "/right_%05d.png", i);
        EXPECT_TRUE(fs::exists(dir + name));
    }
    EXPECT_FALSE(fs::exists(dir + "/frame_00007.png"));
    EXPECT_EQ(s["frames"], 7);
    EXPECT_EQ(s["frame_hashes"].size(), 7u);
    EXPECT_EQ(s["clock"], "virtual");
    EXPECT_EQ(s["frame_size"][0], 320);
    // Frame n is rendered at n / 90 s: floor(6 * 120 / 90) = 8 fixed steps by the last one.
    EXPECT_EQ(s["fixed_steps"], 8);
    for (const char* k : {"update_ms", "render_cpu_ms", "gpu_ms", "output_ms", "frame_ms", "interval_ms"})
        for (const char* p : {"median", "p95", "p99"}) EXPECT_TRUE(s["summary"][k].contains(p)) << k << p;
    // The frame hash is of the frame's pixels.
    auto first = runtime::read_png(dir + "/frame_00000.png");
    EXPECT_EQ(runtime::hash_hex(0).size(), s["frame_hashes"][0].get<std::string>().size());
    char hex[17];
    std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(runtime::image_hash(*first)));
    EXPECT_EQ(s["frame_hashes"][0], hex);
    // The rotor turns: consecutive frames differ.
    EXPECT_NE(s["frame_hashes"][0], s["frame_hashes"][1]);
}

TEST(DemoCli, SameRunSamePixelsWhateverTheThreading) {
    const std::vector<std::string> args = {"helicopter", "--size", "256x144", "--frames", "12", "--no-frames"};
    const json a = run_demo(scratch_dir("det_a"), args);
    const json b = run_demo(scratch_dir("det_b"), args);
    const json c = run_demo(scratch_dir("det_c"), args, {{"LP_NUM_THREADS", "1"}, {"mesa_glthread", "false"}});
    ASSERT_EQ(a["frame_hashes"].size(), 12u);
    EXPECT_EQ(a["frame_hashes"], b["frame_hashes"]);
    EXPECT_EQ(a["frame_hashes"], c["frame_hashes"]);
    const json l = run_demo(scratch_dir("det_l"), {"landscape", "--size", "256x144", "--frames", "3", "--no-frames",
                                                   "--tracker", "sim:wobble"});
    const json l2 = run_demo(scratch_dir("det_l2"), {"landscape", "--size", "256x144", "--frames", "3", "--no-frames",
                                                     "--tracker", "sim:wobble"});
    EXPECT_EQ(l["frame_hashes"], l2["frame_hashes"]);
}

TEST(DemoCli, AutoParallaxFitsTheBudget) {
    const std::vector<std::string> base = {"helicopter", "--size", "160x90", "--frames", "6", "--no-frames"};
    const json plain = run_demo(scratch_dir("par_plain"), base);
    std::vector<std::string> with_auto = base;
    with_auto.push_back("--auto-parallax");
    const json fitted = run_demo(scratch_dir("par_auto"), with_auto);
    EXPECT_GT(plain["over_budget_frames"].get<int>(), 0);
    EXPECT_EQ(fitted["over_budget_frames"].get<int>(), 0);
    for (const auto& f : fitted["per_frame"]) {
        EXPECT_LT(f["eye_separation_mm"].get<double>(), 63.0);
        // At most 1 degree either way.
        EXPECT_LE(f["parallax_far_deg"].get<double>(), 1.0 + 1e-6);
        EXPECT_GE(f["parallax_near_deg"].get<double>(), -1.0 - 1e-6);
    }
    for (const auto& f : plain["per_frame"]) EXPECT_DOUBLE_EQ(f["eye_separation_mm"].get<double>(), 63.0);
}

TEST(DemoCli, MonoRendersOneEye) {
    const json s = run_demo(scratch_dir("mono"),
                            {"helicopter", "--stereo", "mono", "--size", "160x90", "--frames", "2", "--no-frames"});
    const json st = run_demo(scratch_dir("stereo"), {"helicopter", "--stereo", "anaglyph", "--size", "160x90",
                                                     "--frames", "2", "--no-frames"});
    EXPECT_EQ(2 * s["per_frame"][0]["drawn"].get<int>() + 2 * s["per_frame"][0]["culled"].get<int>(),
              st["per_frame"][0]["drawn"].get<int>() + st["per_frame"][0]["culled"].get<int>());
}

// The dynamic-surface demos animate (the frames change) and repeat exactly (the same run,
// the same hashes); a glTF model plays its clip.
TEST(DemoCli, MorphSkinnedAndGltfAnimateDeterministically) {
    const std::string fox = source_dir() + "/tests/data/gltf/Fox.glb";
    for (const std::vector<std::string>& args :
         std::vector<std::vector<std::string>>{{"morph"},
                                               {"skinned"},
                                               {"gltf", "--model", fox, "--clip", "Walk"},
                                               {"gltf", "--model", source_dir() + "/tests/data/gltf/SimpleSkin.gltf"},
                                               {"gltf", "--model", fox, "--skinning", "dqs"}}) {
        SCOPED_TRACE(args[0] + (args.size() > 2 ? " " + args[2] : ""));
        std::vector<std::string> a = args;
        a.insert(a.end(), {"--frames", "45", "--size", "96x54", "--no-frames"});
        const json one = run_demo(scratch_dir("dyn_a"), a), two = run_demo(scratch_dir("dyn_b"), a);
        ASSERT_EQ(one["frame_hashes"].size(), 45u);
        EXPECT_EQ(one["frame_hashes"], two["frame_hashes"]);
        EXPECT_NE(one["frame_hashes"][0], one["frame_hashes"][44]);
    }
}

TEST(DemoCli, GltfNeedsAReadableModelAndAKnownClip) {
    auto r = run_process({vergence_binary(), "demo", "gltf", "--headless", "--frames", "1"});
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_EQ(r.err, "vergence: error: demo gltf needs --model FILE (a .gltf or .glb)\n");
    const std::string fox = source_dir() + "/tests/data/gltf/Fox.glb";
    r = run_process(
        {vergence_binary(), "demo", "gltf", "--model", fox, "--clip", "Sit", "--headless", "--frames", "1"});
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_EQ(r.err, "vergence: error: " + fox + ": no clip 'Sit'; the model has: Survey, Walk, Run\n");
    const std::string bad = scratch_dir("bad_gltf") + "/bad.gltf";
    std::ofstream(bad)
        << R"({"asset": {"version": "2.0"}, "meshes": [{"primitives": [{"attributes": {"POSITION": 3}}]}], "nodes": [{"mesh": 0}]})";
    r = run_process({vergence_binary(), "demo", "gltf", "--model", bad, "--headless", "--frames", "1", "--out",
                     scratch_dir("bad_out")});
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_NE(r.err.find(bad + ": "), std::string::npos) << r.err;
    r = run_process({vergence_binary(), "demo", "helicopter", "--model", fox, "--headless", "--frames", "1"});
    EXPECT_EQ(r.exit_code, 2);
}

// The collision demo prints its events: entry and exit alternating, twice in 6 s (the
// objects meet once per 4 s cycle), each exit some steps after its entry.
TEST(DemoCli, CollisionDemoPrintsEntryAndExit) {
    const auto r = run_process({vergence_binary(), "demo", "collision", "--headless", "--frames", "720", "--size",
                                "64x36", "--no-frames", "--out", scratch_dir("collision_demo")});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    std::vector<std::pair<std::string, long long>> events;
    for (const std::string& line : lines(r.out)) {
        char kind[16];
        long long step = 0;
        if (std::sscanf(line.c_str(), "collision %15[a-z]: sphere and box at step %lld", kind, &step) == 2)
            events.push_back({kind, step});
    }
    ASSERT_EQ(events.size(), 4u) << r.out;
    for (std::size_t i = 0; i < events.size(); ++i) {
        EXPECT_EQ(events[i].first, i % 2 ? "exit" : "entry");
        if (i) {
            EXPECT_GT(events[i].second, events[i - 1].second);
        }
    }
    EXPECT_EQ(events[2].second - events[0].second, 480);  // one Alpha cycle, 4 s at 120 Hz
}

// Navigation: flying straight ahead for 10 s, the viewer passes through the helicopter and
// out of the scene (nothing left in front: no crossed parallax); with --collide it is
// stopped by what it meets and the scene stays in front of it.
TEST(DemoCli, CollideStopsTheViewer) {
    const std::string dir = scratch_dir("collide");
    { std::ofstream(dir + "/ahead.txt") << "0 axis y -1\n"; }
    const std::vector<std::string> common{
        "helicopter", "--controller", "sim:" + dir + "/ahead.txt", "--frames", "900", "--size", "64x36", "--no-frames"};
    auto free_args = common;
    auto collide_args = common;
    collide_args.push_back("--collide");
    const json free = run_demo(dir + "/free", free_args), stopped = run_demo(dir + "/stopped", collide_args);
    EXPECT_EQ(free["per_frame"][899]["parallax_near_mm"].get<double>(), 0.0);
    EXPECT_LT(stopped["per_frame"][899]["parallax_near_mm"].get<double>(), -1.0);
}

// The sparkler is deterministic for its seed: two runs give the same frames; more sparks
// draw more triangles (two per spark per eye), about N alive after the first second.
TEST(DemoCli, SparklerIsDeterministicAndScalesWithParticles) {
    const std::string dir = scratch_dir("sparkler");
    const std::vector<std::string> args{"sparkler", "--size", "96x54", "--frames", "120", "--no-frames"};
    const json a = run_demo(dir + "/a", args), b = run_demo(dir + "/b", args);
    EXPECT_EQ(a["frame_hashes"], b["frame_hashes"]);
    EXPECT_NE(a["frame_hashes"][10], a["frame_hashes"][100]);
    auto more = args;
    more.insert(more.end(), {"--particles", "8000"});
    const json c = run_demo(dir + "/c", more);
    // The stick is 12 slices: 48 triangles, drawn in both eyes; the sparks' quads are the rest.
    const auto sparks = [](const json& s) { return (s["per_frame"][119]["triangles"].get<long>() - 2 * 48) / 4; };
    EXPECT_NEAR(static_cast<double>(sparks(a)), 2000, 400);
    EXPECT_NEAR(static_cast<double>(sparks(c)), 8000, 1600);
    const auto r =
        run_process({vergence_binary(), "demo", "helicopter", "--particles", "10", "--headless", "--frames", "1"});
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_NE(r.err.find("--particles is for demo sparkler"), std::string::npos) << r.err;
}

// The lod demo's spheres swing away and back: the triangles drawn fall as the levels get
// coarser (48 x 24 slices near, 4 x 2 far) and come back.
TEST(DemoCli, LodLevelsFollowTheDistance) {
    const json s = run_demo(scratch_dir("lod"), {"lod", "--size", "96x54", "--frames", "900", "--no-frames"});
    const auto& f = s["per_frame"];
    const long near = f[0]["triangles"].get<long>(), far = f[450]["triangles"].get<long>(),
               back = f[899]["triangles"].get<long>();
    // Three spheres in two eyes: near 3 * 2 * (48 * 24 * 2 - 2 * 48) more than far's 4 x 2 ones.
    EXPECT_EQ(near - far, 6 * ((48 * 24 * 2 - 2 * 48) - (4 * 2 * 2 - 2 * 4)));
    EXPECT_EQ(back, near);
}

// Fog modes chosen on the command line: each draws the landscape differently, and the
// frame records which.
TEST(DemoCli, LandscapeFogModes) {
    std::set<std::string> hashes;
    for (const char* mode : {"none", "linear", "exp", "exp2"}) {
        const json s = run_demo(scratch_dir(std::string("fog_") + mode),
                                {"landscape", "--size", "96x54", "--frames", "1", "--no-frames", "--fog", mode});
        EXPECT_EQ(s["per_frame"][0]["fog"], mode);
        hashes.insert(s["frame_hashes"][0].get<std::string>());
    }
    EXPECT_EQ(hashes.size(), 4u);
    const auto r =
        run_process({vergence_binary(), "demo", "landscape", "--fog", "thick", "--headless", "--frames", "1"});
    EXPECT_EQ(r.exit_code, 2);
}

}  // namespace
}  // namespace vergence::test
