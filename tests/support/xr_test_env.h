// The in-process OpenXR tests' environment: the real loader pointed at the suite's test
// runtime (tests/support/xr_test_runtime.cpp), its headset described by `config`. The loader
// reads the environment when an instance is made, so this comes first.
#pragma once

#include <cstdlib>
#include <fstream>
#include <string>

#include <nlohmann/json.hpp>

namespace vergence::test {

// Writes `config` into dir/config.json and points XR_RUNTIME_JSON and VERGENCE_XR_TEST_CONFIG
// at the runtime and it.
inline void use_xr_test_runtime(const std::string& dir, const nlohmann::json& config) {
    std::ofstream(dir + "/config.json") << config.dump();
    setenv("XR_RUNTIME_JSON", VERGENCE_XR_TEST_RUNTIME_JSON, 1);
    setenv("VERGENCE_XR_TEST_CONFIG", (dir + "/config.json").c_str(), 1);
}

}  // namespace vergence::test
