// `vergence xr-info` against the test runtime (tests/support/xr_test_runtime.cpp) through the
// real Khronos loader, with Khronos' core validation layer on: what it prints is what the
// runtime was configured to serve, and a missing or failing runtime is one clear line.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>

#include "tests/support/process.h"

namespace vergence::test {
namespace {

using nlohmann::json;
namespace fs = std::filesystem;

constexpr const char* kValidationManifest =
    "/usr/share/openxr/1/api_layers/explicit.d/XrApiLayer_core_validation.x86_64-linux-gnu.json";

// The environment of a run against the test runtime configured by `config`, validated.
struct XrRun {
    std::string dir;
    std::map<std::string, std::string> env;
    explicit XrRun(const std::string& name, const json& config = json::object()) : dir(scratch_dir(name)) {
        std::ofstream(dir + "/config.json") << config.dump();
        env = {{"XR_RUNTIME_JSON", VERGENCE_XR_TEST_RUNTIME_JSON},
               {"VERGENCE_XR_TEST_CONFIG", dir + "/config.json"},
               {"XR_ENABLE_API_LAYERS", "XR_APILAYER_LUNARG_core_validation"},
               {"XR_CORE_VALIDATION_FILE_NAME", dir + "/validation.txt"}};
    }
    ProcessResult run(const std::vector<std::string>& args) const {
        std::vector<std::string> argv = {vergence_binary()};
        argv.insert(argv.end(), args.begin(), args.end());
        return run_process(argv, env);
    }
    // What the validation layer said (nothing, for a run that follows the specification).
    std::string validation(const ProcessResult& r) const {
        std::string said = file_text(dir + "/validation.txt");
        if (r.out.find("VALID_") != std::string::npos) said += r.out;
        return said;
    }
};

bool validation_layer_installed() { return fs::exists(kValidationManifest); }

TEST(XrInfo, JsonIsWhatTheRuntimeServesInTheContractsFieldsAndOrder) {
    if (!validation_layer_installed()) GTEST_SKIP() << "openxr-layer-corevalidation is not installed (bootstrap.sh)";
    const json config = {{"runtime_name", "Test Runtime Name"},
                         {"runtime_version", {3, 14, 159}},
                         {"system_name", "Test HMD"},
                         {"vendor_id", 4242},
                         {"max_layers", 7},
                         {"max_swapchain_width", 3000},
                         {"max_swapchain_height", 2000},
                         {"orientation_tracking", true},
                         {"position_tracking", false},
                         {"views",
                          {{{"recommended_width", 1111},
                            {"recommended_height", 1222},
                            {"max_width", 2333},
                            {"max_height", 2444},
                            {"recommended_samples", 2},
                            {"max_samples", 4}},
                           {{"recommended_width", 1112},
                            {"recommended_height", 1223},
                            {"max_width", 2334},
                            {"max_height", 2445},
                            {"recommended_samples", 1},
                            {"max_samples", 8}}}},
                         {"blend_modes", {"additive", "opaque"}},
                         {"extensions", {"XR_KHR_opengl_enable", "XR_KHR_convert_timespec_time"}}};
    const XrRun x("xr_info_json", config);
    const auto r = x.run({"xr-info", "--json"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const nlohmann::ordered_json j = nlohmann::ordered_json::parse(r.out);
    std::vector<std::string> keys;
    for (const auto& [k, v] : j.items()) keys.push_back(k);
    ASSERT_GE(keys.size(), 6u);
    EXPECT_EQ(
        std::vector<std::string>(keys.begin(), keys.begin() + 6),
        (std::vector<std::string>{"runtime", "system", "view_configuration", "views", "blend_modes", "extensions"}));
    EXPECT_EQ(j["runtime"]["name"], "Test Runtime Name");
    EXPECT_EQ(j["runtime"]["version"], "3.14.159");  // XR_MAKE_VERSION(3, 14, 159) read back
    const auto& s = j["system"];
    EXPECT_EQ(s["name"], "Test HMD");
    EXPECT_EQ(s["vendor_id"], 4242);
    EXPECT_EQ(s["max_layers"], 7);
    EXPECT_EQ(s["max_swapchain_width"], 3000);
    EXPECT_EQ(s["max_swapchain_height"], 2000);
    EXPECT_EQ(s["orientation_tracking"], true);
    EXPECT_EQ(s["position_tracking"], false);
    EXPECT_EQ(j["view_configuration"], "primary_stereo");
    ASSERT_EQ(j["views"].size(), 2u);
    // Each view as the runtime was told to serve it, in the contract's field names.
    EXPECT_EQ(json::parse(j["views"].dump()), config["views"]);
    EXPECT_EQ(j["blend_modes"], json({"additive", "opaque"}));
    // The runtime's extensions, and the loader's own (XR_EXT_debug_utils) beside them.
    const auto& ext = j["extensions"];
    for (const char* e : {"XR_KHR_opengl_enable", "XR_KHR_convert_timespec_time"})
        EXPECT_NE(std::find(ext.begin(), ext.end(), e), ext.end()) << e;
    EXPECT_EQ(std::find(ext.begin(), ext.end(), "XR_MNDX_egl_enable"), ext.end());
    EXPECT_EQ(x.validation(r), "");
}

TEST(XrInfo, TextSaysTheSameInLines) {
    if (!validation_layer_installed()) GTEST_SKIP() << "openxr-layer-corevalidation is not installed (bootstrap.sh)";
    const XrRun x("xr_info_text", {{"runtime_name", "Lines Runtime"}, {"runtime_version", {1, 2, 3}}});
    const auto r = x.run({"xr-info"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NE(r.out.find("runtime: Lines Runtime 1.2.3\n"), std::string::npos) << r.out;
    // The runtime's defaults: two views of 1280x1440, at most 2560x2880 (xr_test_runtime.cpp).
    EXPECT_NE(r.out.find("view configuration: primary_stereo, 2 views\n"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("  view 1: recommended 1280x1440 (at most 2560x2880)"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("blend modes: opaque\n"), std::string::npos) << r.out;
    EXPECT_EQ(x.validation(r), "");
}

// No XR_RUNTIME_JSON and no active_runtime.json where the loader looks: the line says where.
TEST(XrInfo, NoRuntimeSaysWhereToPutOne) {
    if (fs::exists("/etc/openxr/1/active_runtime.json"))
        GTEST_SKIP() << "/etc/openxr/1/active_runtime.json exists: a runtime is installed system-wide";
    XrRun x("xr_info_none");
    x.env["XR_RUNTIME_JSON"] = "";
    x.env["XDG_CONFIG_HOME"] = x.dir + "/config-home";
    x.env["XDG_CONFIG_DIRS"] = x.dir + "/config-dirs";
    const auto r = x.run({"xr-info", "--json"});
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_EQ(r.out, "");
    EXPECT_NE(r.err.find("vergence: error: no OpenXR runtime is active"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find(x.dir + "/config-home/openxr/1/active_runtime.json"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("XR_RUNTIME_JSON"), std::string::npos) << r.err;
    EXPECT_EQ(lines(r.err).size(), 1u) << r.err;
}

TEST(XrInfo, AManifestThatPointsAtNothingIsNamed) {
    XrRun x("xr_info_nothing");
    for (const std::string& manifest : {x.dir + "/absent.json", x.dir + "/no_library.json"}) {
        std::ofstream(x.dir + "/no_library.json")
            << R"({"file_format_version": "1.0.0", "runtime": {"library_path": "./libnot_there.so"}})";
        x.env["XR_RUNTIME_JSON"] = manifest;
        const auto r = x.run({"xr-info"});
        EXPECT_EQ(r.exit_code, 2) << manifest;
        EXPECT_EQ(r.out, "");
        EXPECT_NE(r.err.find("no OpenXR runtime could be loaded from XR_RUNTIME_JSON=" + manifest), std::string::npos)
            << r.err;
    }
}

TEST(XrInfo, ARuntimeThatFailsOrHasNoHeadsetSaysSo) {
    if (!validation_layer_installed()) GTEST_SKIP() << "openxr-layer-corevalidation is not installed (bootstrap.sh)";
    // Without the validation layer: Debian's 1.0.20 layer mishandles a failed xrCreateInstance
    // (it reports an internal error and returns XR_ERROR_INITIALIZATION_FAILED instead of the
    // runtime's code; docs/DEVICES.md).
    XrRun failing("xr_info_failing", {{"fail_create_instance", true}});
    failing.env.erase("XR_ENABLE_API_LAYERS");
    auto r = failing.run({"xr-info"});
    EXPECT_EQ(lines(r.err).size(), 1u) << r.err;  // the loader's own log lines are not shown
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_NE(r.err.find("xrCreateInstance returned XR_ERROR_RUNTIME_FAILURE"), std::string::npos) << r.err;
    const XrRun no_hmd("xr_info_no_hmd", {{"no_hmd", true}});
    r = no_hmd.run({"xr-info", "--json"});
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_EQ(r.out, "");
    EXPECT_NE(r.err.find("no head-mounted display ready"), std::string::npos) << r.err;
    EXPECT_EQ(no_hmd.validation(r), "");
}

}  // namespace
}  // namespace vergence::test
