// `vergence xr-info [--json]`: what the active OpenXR runtime says of itself and its
// head-mounted display (runtime/xr/xr_system.h), as hello_xr and openxr_runtime_list print it.
#include <cstdio>
#include <memory>
#include <string>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "app/commands.h"
#include "application/options.h"
#include "runtime/xr/xr_system.h"

namespace vergence::app {

using namespace vergence::application;

namespace {

// The fields and their order are a contract (issue 16); more may follow them.
nlohmann::ordered_json to_json(const runtime::XrSystemInfo& s) {
    nlohmann::ordered_json j;
    j["runtime"] = {{"name", s.runtime_name}, {"version", s.runtime_version}};
    j["system"] = {{"name", s.system_name},
                   {"vendor_id", s.vendor_id},
                   {"max_layers", s.max_layers},
                   {"max_swapchain_width", s.max_swapchain_width},
                   {"max_swapchain_height", s.max_swapchain_height},
                   {"orientation_tracking", s.orientation_tracking},
                   {"position_tracking", s.position_tracking}};
    j["view_configuration"] = s.view_configuration;
    j["views"] = nlohmann::ordered_json::array();
    for (const auto& v : s.views)
        j["views"].push_back({{"recommended_width", v.recommended_width},
                              {"recommended_height", v.recommended_height},
                              {"max_width", v.max_width},
                              {"max_height", v.max_height},
                              {"recommended_samples", v.recommended_samples},
                              {"max_samples", v.max_samples}});
    j["blend_modes"] = s.blend_modes;
    j["extensions"] = s.extensions;
    return j;
}

void print_text(const runtime::XrSystemInfo& s) {
    auto yes = [](bool b) { return b ? "yes" : "no"; };
    std::printf("runtime: %s %s\n", s.runtime_name.c_str(), s.runtime_version.c_str());
    std::printf("system: %s (vendor id %u)\n", s.system_name.c_str(), s.vendor_id);
    std::printf("  tracking: orientation %s, position %s\n", yes(s.orientation_tracking), yes(s.position_tracking));
    std::printf("  at most %u layers; swapchain images up to %ux%u\n", s.max_layers, s.max_swapchain_width,
                s.max_swapchain_height);
    std::printf("view configuration: %s, %zu views\n", s.view_configuration.c_str(), s.views.size());
    for (std::size_t i = 0; i < s.views.size(); ++i) {
        const auto& v = s.views[i];
        std::printf("  view %zu: recommended %ux%u (at most %ux%u), %u samples (at most %u)\n", i, v.recommended_width,
                    v.recommended_height, v.max_width, v.max_height, v.recommended_samples, v.max_samples);
    }
    std::string modes;
    for (const auto& m : s.blend_modes) modes += (modes.empty() ? "" : ", ") + m;
    std::printf("blend modes: %s\n", modes.c_str());
    std::printf("extensions (%zu):\n", s.extensions.size());
    for (const auto& e : s.extensions) std::printf("  %s\n", e.c_str());
}

}  // namespace

Command add_xr_info_command(CLI::App& cli) {
    auto json = std::make_shared<bool>(false);
    auto* x = cli.add_subcommand("xr-info", "What the active OpenXR runtime and its headset offer");
    x->add_flag("--json", *json, "Print JSON");
    return {x, [json] {
                auto info = runtime::query_xr_system();
                if (!info) return fail(info.error().message);
                if (*json) std::printf("%s\n", to_json(*info).dump(2).c_str());
                else print_text(*info);
                return 0;
            }};
}

}  // namespace vergence::app
