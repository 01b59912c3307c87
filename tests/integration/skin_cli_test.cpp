// `vergence skin --json` against tests/reference/gltf_skin.py's skinning of the shared models
// (tests/data/gltf/*.clipN.tT.json, the glTF formulas in plain Python), within 1e-3.
#include <gtest/gtest.h>

#include <sys/stat.h>
#include <unistd.h>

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
    const std::map<std::string, std::vector<std::string>> clips{{"SimpleSkin", {""}},
                                                                {"Fox", {"Survey", "Walk", "Run"}}};
    std::vector<Case> out;
    const std::regex name(R"((SimpleSkin|Fox)\.clip(\d+)\.t([0-9.]+)\.json)");
    for (const auto& e : std::filesystem::directory_iterator(source_dir() + "/tests/data/gltf")) {
        std::smatch m;
        const std::string f = e.path().filename();
        if (!std::regex_match(f, m, name)) continue;
        out.push_back({f, m[1].str() == "Fox" ? "Fox.glb" : "SimpleSkin.gltf",
                       clips.at(m[1].str()).at(std::stoul(m[2].str())), m[3].str()});
    }
    std::sort(out.begin(), out.end(), [](const Case& a, const Case& b) { return a.reference < b.reference; });
    return out;
}

// `vergence skin --json` output against a reference file's meshes, within 1e-3.
void expect_reference(const nlohmann::json& got, const std::string& reference) {
    std::ifstream in(source_dir() + "/tests/data/gltf/" + reference);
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
        expect_reference(nlohmann::json::parse(r.out), c.reference);
    }
}

// Issue 7: times outside the keys clamp to the first or last key, so a time before the first
// key (SimpleSkin's is at 0 s) is that key's pose: the reference's at 0 s, and exactly what
// --time 0 prints. (Refused as negative for a while.)
TEST(SkinCli, ATimeBeforeTheFirstKeyIsTheFirstKeysPose) {
    const std::string model = source_dir() + "/tests/data/gltf/SimpleSkin.gltf";
    const auto at0 = run_process({vergence_binary(), "skin", "--model", model, "--time", "0", "--json"});
    ASSERT_EQ(at0.exit_code, 0) << at0.err;
    for (const char* t : {"-1", "-0.25", "-9.2e9"}) {
        SCOPED_TRACE(t);
        const auto r = run_process({vergence_binary(), "skin", "--model", model, "--time", t, "--json"});
        ASSERT_EQ(r.exit_code, 0) << r.err;
        EXPECT_EQ(r.out, at0.out);
        expect_reference(nlohmann::json::parse(r.out), "SimpleSkin.clip0.t0.json");
    }
}

TEST(SkinCli, DqsRunsAndStaysCloseToLbsOnTheFox) {
    const std::string fox = source_dir() + "/tests/data/gltf/Fox.glb";
    const auto lbs =
        run_process({vergence_binary(), "skin", "--model", fox, "--clip", "Run", "--time", "0.3", "--json"});
    const auto dqs = run_process(
        {vergence_binary(), "skin", "--model", fox, "--clip", "Run", "--time", "0.3", "--method", "dqs", "--json"});
    ASSERT_EQ(dqs.exit_code, 0) << dqs.err;
    const auto a = nlohmann::json::parse(lbs.out)["meshes"][0]["positions"],
               b = nlohmann::json::parse(dqs.out)["meshes"][0]["positions"];
    ASSERT_EQ(a.size(), b.size());
    double worst = 0, any = 0;
    for (std::size_t i = 0; i < a.size(); ++i) {
        const double d = std::abs(a[i].get<double>() - b[i].get<double>());
        worst = std::max(worst, d);
        any += d;
    }
    EXPECT_GT(any, 0);  // the methods differ where joints blend...
    EXPECT_LT(worst, 5.0);  // ...by a little on a fox about 150 units long
}

TEST(SkinCli, BadInputIsOneClearLine) {
    const std::string fox = source_dir() + "/tests/data/gltf/Fox.glb";
    auto r = run_process({vergence_binary(), "skin", "--model", fox, "--clip", "Dance", "--time", "0"});
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_EQ(r.err, "vergence: error: " + fox + ": no clip 'Dance'; the model has: Survey, Walk, Run\n");
    r = run_process({vergence_binary(), "skin", "--model", "/nonexistent.glb", "--time", "0"});
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_EQ(r.err, "vergence: error: cannot read /nonexistent.glb: No such file or directory\n");
    r = run_process({vergence_binary(), "skin", "--model", fox, "--time", "0", "--method", "spline"});
    EXPECT_EQ(r.exit_code, 2);
}

// ---- paths, the files a model names, nesting and times ---------------------------------

// A skinned triangle (one joint) whose buffer is the file `uri` beside it: positions (36
// bytes), joints (12) and weights (48). Writes the model and, unless told not to, the buffer.
std::string write_triangle(const std::string& dir, const std::string& uri, bool write_buffer = true) {
    std::string bin;
    auto put = [&bin](const auto& v) { bin.append(reinterpret_cast<const char*>(&v), sizeof v); };
    for (float f : {0.f, 0.f, 0.f, 1.f, 0.f, 0.f, 0.f, 1.f, 0.f}) put(f);
    for (int v = 0; v < 3; ++v) put(std::uint32_t{0});  // joint 0 four times, as unsigned bytes
    for (int v = 0; v < 3; ++v)
        for (float f : {1.f, 0.f, 0.f, 0.f}) put(f);
    if (write_buffer) std::ofstream(dir + "/" + uri, std::ios::binary) << bin;
    const std::string model = dir + "/triangle.gltf";
    std::ofstream(model) << R"({"asset": {"version": "2.0"}, "scenes": [{"nodes": [0, 1]}],
        "nodes": [{"mesh": 0, "skin": 0}, {"name": "bone", "translation": [0, 0, 2]}], "skins": [{"joints": [1]}],
        "meshes": [{"name": "tri", "primitives": [{"attributes": {"POSITION": 0, "JOINTS_0": 1, "WEIGHTS_0": 2}}]}],
        "buffers": [{"uri": ")"
                         << uri << R"(", "byteLength": 96}],
        "bufferViews": [{"buffer": 0, "byteLength": 36}, {"buffer": 0, "byteOffset": 36, "byteLength": 12},
                        {"buffer": 0, "byteOffset": 48, "byteLength": 48}],
        "accessors": [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3"},
                      {"bufferView": 1, "componentType": 5121, "count": 3, "type": "VEC4"},
                      {"bufferView": 2, "componentType": 5126, "count": 3, "type": "VEC4"}]})";
    return model;
}

ProcessResult skin_at_0(const std::string& model) {
    return run_process({vergence_binary(), "skin", "--model", model, "--time", "0", "--json"});
}

// --model was read with an ifstream: a directory aborted with an uncaught std::ios_failure,
// a FIFO without a writer waited for ever.
TEST(SkinCli, AModelPathThatIsNotARegularFileIsOneClearLine) {
    const std::string dir = scratch_dir("skin_model_paths");
    auto r = skin_at_0(dir);
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_EQ(r.err, "vergence: error: cannot read " + dir + ": it is a directory, not a regular file\n");
    const std::string fifo = dir + "/fifo.gltf";
    ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
    r = skin_at_0(fifo);
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_EQ(r.err, "vergence: error: cannot read " + fifo + ": it is a FIFO, not a regular file\n");
    r = skin_at_0("/dev/zero");
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_EQ(r.err, "vergence: error: cannot read /dev/zero: it is a character device, not a regular file\n");
}

TEST(SkinCli, AnUnreadableModelIsOneClearLine) {
    const std::string model = write_triangle(scratch_dir("skin_unreadable"), "triangle.bin");
    ASSERT_EQ(::chmod(model.c_str(), 0), 0);
    std::vector<std::string> args{vergence_binary(), "skin", "--model", model, "--time", "0"};
    if (::geteuid() == 0) {
        // Root reads mode-0 files: run as nobody instead (util-linux's setpriv).
        if (::access("/usr/bin/setpriv", X_OK) != 0)
            GTEST_SKIP() << "running as root without setpriv: no unreadable file to test";
        args.insert(args.begin(), {"/usr/bin/setpriv", "--reuid=65534", "--regid=65534", "--clear-groups"});
    }
    const auto r = run_process(args);
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_EQ(r.err, "vergence: error: cannot read " + model + ": Permission denied\n");
}

// tinygltf opened the buffers and images a model names itself. They go through the same
// checks now: a URI naming a directory, a FIFO or a device is an error, and one climbing out
// with "../" is read as tinygltf reads it.
TEST(SkinCli, TheFilesAModelNamesAreReadWithTheSameChecks) {
    const std::string dir = scratch_dir("skin_model_uris");
    std::filesystem::create_directories(dir + "/sub");
    auto r = skin_at_0(write_triangle(dir, "triangle.bin"));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    // The bone lifts the triangle by 2 (joint matrix = translate(0, 0, 2), no inverse bind).
    EXPECT_EQ(nlohmann::json::parse(r.out)["meshes"][0]["positions"], nlohmann::json({0, 0, 2, 1, 0, 2, 0, 1, 2}));
    // A model in `folder` naming `uri`: refused with "MODEL: <said>".
    auto refuses = [](const std::string& folder, const std::string& uri, const std::string& said) {
        SCOPED_TRACE(uri);
        const std::string model = write_triangle(folder, uri, false);
        const auto refused = skin_at_0(model);
        EXPECT_EQ(refused.exit_code, 2);
        EXPECT_EQ(refused.err, "vergence: error: " + model + ": " + said + "\n");
    };
    ASSERT_EQ(::mkfifo((dir + "/pipe.bin").c_str(), 0600), 0);
    refuses(dir, "sub", "cannot read " + dir + "/sub: it is a directory, not a regular file");
    refuses(dir, "pipe.bin", "cannot read " + dir + "/pipe.bin: it is a FIFO, not a regular file");
    refuses(dir, "missing.bin",
            "cannot read " + dir + "/missing.bin: No such file or directory (a file the model names)");
    // Out of the model's folder with ../: allowed, and checked the same way.
    const std::string inner = dir + "/sub";
    write_triangle(dir, "up.bin");
    r = skin_at_0(write_triangle(inner, "../up.bin", false));
    EXPECT_EQ(r.exit_code, 0) << r.err;
    refuses(inner, "../pipe.bin", "cannot read " + inner + "/../pipe.bin: it is a FIFO, not a regular file");
    const std::string zero = "../../../../../../../../../../../../dev/zero";
    refuses(inner, zero, "cannot read " + inner + "/" + zero + ": it is a character device, not a regular file");
}

// 30,000 nested arrays overflowed the stack in tinygltf's parse (SIGSEGV).
TEST(SkinCli, DeepNestingIsAnErrorNotACrash) {
    const std::string dir = scratch_dir("skin_deep");
    const std::string prefix = R"({"asset":{"version":"2.0"},"extras":)";
    const std::string json = prefix + std::string(30000, '[') + std::string(30000, ']') + "}";
    std::ofstream(dir + "/deep.gltf") << json;
    auto r = skin_at_0(dir + "/deep.gltf");
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_EQ(r.err, "vergence: error: " + dir + "/deep.gltf:1:" + std::to_string(prefix.size() + 256) +
                         ": JSON nested deeper than 256 levels\n");
    // A .glb: 12-byte header, then the JSON chunk's length and type, then its bytes.
    std::string chunk = json;
    chunk.resize((chunk.size() + 3) / 4 * 4, ' ');
    std::string glb = "glTF";
    auto put = [&glb](std::uint32_t v) { glb.append(reinterpret_cast<const char*>(&v), 4); };
    put(2);
    put(static_cast<std::uint32_t>(20 + chunk.size()));
    put(static_cast<std::uint32_t>(chunk.size()));
    put(0x4E4F534A);
    std::ofstream(dir + "/deep.glb", std::ios::binary) << glb << chunk;
    r = skin_at_0(dir + "/deep.glb");
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_EQ(r.err, "vergence: error: " + dir + "/deep.glb (JSON chunk):1:" + std::to_string(prefix.size() + 256) +
                         ": JSON nested deeper than 256 levels\n");
}

// --time nan printed NaN vertices and exited 0. The range is what a nanosecond Time holds
// either way of 0: +-9.2e9 s.
TEST(SkinCli, TimesThatAreNotFiniteOrOutOfRangeAreErrors) {
    const std::string model = source_dir() + "/tests/data/gltf/SimpleSkin.gltf";
    for (const char* t : {"nan", "inf", "-inf", "1e300", "-1e300", "9.3e9", "-9.3e9"}) {
        SCOPED_TRACE(t);
        const auto r = run_process({vergence_binary(), "skin", "--model", model, "--time", t});
        EXPECT_EQ(r.exit_code, 2);
        EXPECT_EQ(r.err.rfind("vergence: error: --time " + std::string(t), 0), 0u) << r.err;
        EXPECT_EQ(r.out, "");
    }
}

}  // namespace
}  // namespace vergence::test
