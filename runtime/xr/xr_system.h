// What the active OpenXR runtime says of itself and its head-mounted display: the runtime,
// the system's properties, its view configuration's views, blend modes and the instance
// extensions on offer (what `vergence xr-info` prints, as hello_xr and openxr_runtime_list do).
// No runtime, one that fails or no HMD is an error that says what is missing and how to get it.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "base/result.h"

namespace vergence::runtime {

struct XrViewInfo {
    std::uint32_t recommended_width = 0, recommended_height = 0, max_width = 0, max_height = 0;
    std::uint32_t recommended_samples = 0, max_samples = 0;
};

struct XrSystemInfo {
    std::string runtime_name;
    std::string runtime_version;  // "major.minor.patch" of the runtime's XrVersion
    std::string system_name;
    std::uint32_t vendor_id = 0;
    std::uint32_t max_layers = 0, max_swapchain_width = 0, max_swapchain_height = 0;
    bool orientation_tracking = false, position_tracking = false;
    std::string view_configuration;  // primary_stereo when offered, else the runtime's first
    std::vector<XrViewInfo> views;
    std::vector<std::string> blend_modes;  // opaque, additive, alpha_blend
    std::vector<std::string> extensions;  // every instance extension, the loader's included
};

// Creates an instance of the active runtime (XR_RUNTIME_JSON, or the active_runtime.json of
// the XDG configuration folders), asks it, and destroys it.
Result<XrSystemInfo> query_xr_system();

// "1.2.3" from an XrVersion (OpenXR's bits: major 63..48, minor 47..32, patch 31..0).
std::string xr_version_text(std::uint64_t version);

}  // namespace vergence::runtime
