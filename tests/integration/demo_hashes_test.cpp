// The demo scenes run through the application API (sims/scenes/demo_app.h) and draw what they
// drew before it: each run in tests/data/demo_hashes.json, written by the executable before
// the change, gives the same frame hashes (pixels, bindings, flying and picking included).
#include <gtest/gtest.h>

#include <fstream>

#include <nlohmann/json.hpp>

#include "tests/support/process.h"

namespace vergence::test {
namespace {

using nlohmann::json;

TEST(DemoHashes, EveryDemoSceneDrawsWhatItDrewBeforeTheApplicationApi) {
    std::ifstream in(source_dir() + "/tests/data/demo_hashes.json");
    ASSERT_TRUE(in) << "tests/data/demo_hashes.json";
    const json runs = json::parse(in)["runs"];
    ASSERT_GE(runs.size(), 9u);  // every scene, and the bound controls
    for (const auto& [name, run] : runs.items()) {
        const std::string dir = scratch_dir("demo_hashes_" + name);
        std::vector<std::string> argv = {vergence_binary()};
        for (std::string w : run["command"]) {
            if (const auto at = w.find("{source}"); at != std::string::npos) w.replace(at, 8, source_dir());
            argv.push_back(w);
        }
        for (const char* w : {"--headless", "--no-frames", "--out"}) argv.emplace_back(w);
        argv.push_back(dir);
        const auto r = run_process(argv);
        ASSERT_EQ(r.exit_code, 0) << name << ": " << r.err;
        std::ifstream stats(dir + "/stats.json");
        const json s = json::parse(stats);
        EXPECT_EQ(s["frame_hashes"], run["frame_hashes"]) << name;
    }
}

}  // namespace
}  // namespace vergence::test
