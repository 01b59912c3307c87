#include "runtime/xr/xr_common.h"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <utility>

#include <openxr/openxr_reflection.h>

#include "base/version.h"

namespace vergence::runtime::xr {
namespace {

// Where the loader looks for the active runtime on Linux (docs/OPENXR.md 1.2), for the error
// that says none was found.
std::string runtime_search_paths() {
    std::string paths;
    auto add = [&paths](const std::string& dir) {
        paths += (paths.empty() ? "" : ", ") + dir + "/openxr/1/active_runtime.json";
    };
    const char* home = std::getenv("HOME");
    const char* config_home = std::getenv("XDG_CONFIG_HOME");
    if (config_home && *config_home) add(config_home);
    else if (home) add(std::string(home) + "/.config");
    const char* dirs = std::getenv("XDG_CONFIG_DIRS");
    std::string list = dirs && *dirs ? dirs : "/etc/xdg";
    for (std::size_t start = 0; start <= list.size();) {
        const std::size_t end = std::min(list.find(':', start), list.size());
        if (end > start) add(list.substr(start, end - start));
        start = end + 1;
    }
    add("/etc");
    return paths;
}

}  // namespace

std::string result_name(XrResult r) {
    // The reflection macro expands to the case labels, which clang-format cannot see.
    // clang-format off
    switch (r) {
#define VERGENCE_XR_RESULT(name, value) \
    case name: return #name;
        XR_LIST_ENUM_XrResult(VERGENCE_XR_RESULT)
#undef VERGENCE_XR_RESULT
        default: return "XrResult " + std::to_string(static_cast<int>(r));
    }
    // clang-format on
}

Error xr_error(const char* call, XrResult r) {
    if (r == XR_ERROR_RUNTIME_UNAVAILABLE) {
        if (const char* json = std::getenv("XR_RUNTIME_JSON"); json && *json)
            return Error{std::string("no OpenXR runtime could be loaded from XR_RUNTIME_JSON=") + json +
                         ": the manifest, or the library its runtime.library_path names, is missing or is not an "
                         "OpenXR runtime (XR_LOADER_DEBUG=all says which)"};
        return Error{
            "no OpenXR runtime is active: install one (Monado's monado-service, or SteamVR) and make it the "
            "active runtime (" +
            runtime_search_paths() + "), or point XR_RUNTIME_JSON at its manifest"};
    }
    if (r == XR_ERROR_FORM_FACTOR_UNAVAILABLE)
        return Error{
            "the OpenXR runtime has no head-mounted display ready (xrGetSystem: "
            "XR_ERROR_FORM_FACTOR_UNAVAILABLE): connect the headset, or start the runtime's service, and try "
            "again"};
    return Error{std::string("the OpenXR runtime failed: ") + call + " returned " + result_name(r)};
}

QuietLoader::QuietLoader() {
    if (const char* debug = std::getenv("XR_LOADER_DEBUG"); debug && *debug) return;
    std::fflush(stderr);
    saved_ = dup(STDERR_FILENO);
    const int null = open("/dev/null", O_WRONLY | O_CLOEXEC);
    if (saved_ < 0 || null < 0 || dup2(null, STDERR_FILENO) < 0) restore();
    if (null >= 0) close(null);
}

void QuietLoader::restore() {
    if (saved_ < 0) return;
    std::fflush(stderr);
    dup2(saved_, STDERR_FILENO);
    close(saved_);
    saved_ = -1;
}

Result<std::vector<std::string>> instance_extensions() {
    // The loader finds and loads the runtime here.
    auto ext = enumerate(
        "xrEnumerateInstanceExtensionProperties",
        [](std::uint32_t capacity, std::uint32_t* count, XrExtensionProperties* props) {
            const QuietLoader quiet;
            return xrEnumerateInstanceExtensionProperties(nullptr, capacity, count, props);
        },
        typed<XrExtensionProperties>(XR_TYPE_EXTENSION_PROPERTIES));
    if (!ext) return ext.error();
    std::vector<std::string> names;
    for (const auto& e : *ext) names.emplace_back(e.extensionName);
    return names;
}

std::string enum_name(std::string_view full, std::string_view prefix) {
    std::string s(full.substr(full.rfind(prefix, 0) == 0 ? prefix.size() : 0));
    std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return std::tolower(c); });
    return s;
}

Result<Instance> Instance::create(const std::string& application_name, const std::vector<const char*>& extensions) {
    if (!extensions.empty()) {
        auto offered = instance_extensions();
        if (!offered) return offered.error();
        for (const char* e : extensions)
            if (std::find(offered->begin(), offered->end(), e) == offered->end()) {
                // The headless binding has a way round: a window's GLX context.
                const std::string instead = std::string(e) == "XR_MNDX_egl_enable"
                                                ? "; Monado has it, or run in a window (--window), whose GLX "
                                                  "context goes through XR_KHR_opengl_enable's Xlib binding"
                                                : "";
                return Error{std::string("the OpenXR runtime does not offer ") + e +
                             ", which Vergence needs (vergence xr-info lists what it offers)" + instead};
            }
    }
    auto create = typed<XrInstanceCreateInfo>(XR_TYPE_INSTANCE_CREATE_INFO);
    std::strncpy(create.applicationInfo.applicationName, application_name.c_str(), XR_MAX_APPLICATION_NAME_SIZE - 1);
    std::strncpy(create.applicationInfo.engineName, "Vergence", XR_MAX_ENGINE_NAME_SIZE - 1);
    create.applicationInfo.engineVersion =
        static_cast<std::uint32_t>(kVersionMajor << 16 | kVersionMinor << 8 | kVersionPatch);
    create.applicationInfo.apiVersion = XR_MAKE_VERSION(1, 0, 0);
    create.enabledExtensionCount = static_cast<std::uint32_t>(extensions.size());
    create.enabledExtensionNames = extensions.data();
    Instance instance;
    if (XrResult r =
            [&] {
                const QuietLoader quiet;
                return xrCreateInstance(&create, &instance.handle_);
            }();
        XR_FAILED(r)) {
        instance.handle_ = XR_NULL_HANDLE;
        return xr_error("xrCreateInstance", r);
    }
    return instance;
}

Instance& Instance::operator=(Instance&& o) noexcept {
    std::swap(handle_, o.handle_);
    return *this;
}

Instance::~Instance() {
    if (handle_ != XR_NULL_HANDLE) xrDestroyInstance(handle_);
}

}  // namespace vergence::runtime::xr
