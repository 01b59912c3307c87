#include "runtime/xr/xr_system.h"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string_view>

#include <openxr/openxr.h>
#include <openxr/openxr_reflection.h>

#include "base/version.h"

namespace vergence::runtime {
namespace {

std::string result_name(XrResult r) {
    switch (r) {
#define VERGENCE_XR_RESULT(name, value) \
    case name: return #name;
        XR_LIST_ENUM_XrResult(VERGENCE_XR_RESULT)
#undef VERGENCE_XR_RESULT
                default : return "XrResult " +
                          std::to_string(static_cast<int>(r));
    }
}

// An enum's name the way xr-info prints it: lower case, without the type's prefix.
std::string short_name(std::string_view full, std::string_view prefix) {
    std::string s(full.substr(full.rfind(prefix, 0) == 0 ? prefix.size() : 0));
    std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return std::tolower(c); });
    return s;
}

std::string view_configuration_name(XrViewConfigurationType t) {
    switch (t) {
#define VERGENCE_XR_VIEW(name, value) \
    case name: return short_name(#name, "XR_VIEW_CONFIGURATION_TYPE_");
        XR_LIST_ENUM_XrViewConfigurationType(VERGENCE_XR_VIEW)
#undef VERGENCE_XR_VIEW
                default : return "view_configuration_" +
                          std::to_string(static_cast<int>(t));
    }
}

std::string blend_mode_name(XrEnvironmentBlendMode m) {
    switch (m) {
#define VERGENCE_XR_BLEND(name, value) \
    case name: return short_name(#name, "XR_ENVIRONMENT_BLEND_MODE_");
        XR_LIST_ENUM_XrEnvironmentBlendMode(VERGENCE_XR_BLEND)
#undef VERGENCE_XR_BLEND
                default : return "blend_mode_" +
                          std::to_string(static_cast<int>(m));
    }
}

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

// The error for a failed call: what failed, and what to do about it.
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

// An OpenXR struct zeroed, its type set (the -Wextra-clean form of `T{XR_TYPE_...}`).
template <class T>
T typed(XrStructureType type) {
    T s{};
    s.type = type;
    return s;
}

// The loader logs its own errors to stderr ("Error [GENERAL | ...]") before returning them;
// Vergence says what went wrong in one line of its own, so while the loader finds and loads
// the runtime its stderr goes to /dev/null, unless XR_LOADER_DEBUG asks for its log.
class QuietLoader {
public:
    QuietLoader() {
        if (const char* debug = std::getenv("XR_LOADER_DEBUG"); debug && *debug) return;
        std::fflush(stderr);
        saved_ = dup(STDERR_FILENO);
        const int null = open("/dev/null", O_WRONLY | O_CLOEXEC);
        if (saved_ < 0 || null < 0 || dup2(null, STDERR_FILENO) < 0) restore();
        if (null >= 0) close(null);
    }
    ~QuietLoader() { restore(); }
    QuietLoader(const QuietLoader&) = delete;
    QuietLoader& operator=(const QuietLoader&) = delete;

private:
    void restore() {
        if (saved_ < 0) return;
        std::fflush(stderr);
        dup2(saved_, STDERR_FILENO);
        close(saved_);
        saved_ = -1;
    }
    int saved_ = -1;
};

// An instance for the queries, destroyed with this object.
class Instance {
public:
    ~Instance() {
        if (handle != XR_NULL_HANDLE) xrDestroyInstance(handle);
    }
    XrInstance handle = XR_NULL_HANDLE;
};

}  // namespace

std::string xr_version_text(std::uint64_t v) {
    return std::to_string(XR_VERSION_MAJOR(v)) + "." + std::to_string(XR_VERSION_MINOR(v)) + "." +
           std::to_string(XR_VERSION_PATCH(v));
}

Result<XrSystemInfo> query_xr_system() {
    XrSystemInfo info;
    std::uint32_t n = 0;
    if (XrResult r =
            [&] {
                const QuietLoader quiet;
                return xrEnumerateInstanceExtensionProperties(nullptr, 0, &n, nullptr);
            }();
        XR_FAILED(r))
        return xr_error("xrEnumerateInstanceExtensionProperties", r);
    std::vector<XrExtensionProperties> ext(n, typed<XrExtensionProperties>(XR_TYPE_EXTENSION_PROPERTIES));
    if (XrResult r = xrEnumerateInstanceExtensionProperties(nullptr, n, &n, ext.data()); XR_FAILED(r))
        return xr_error("xrEnumerateInstanceExtensionProperties", r);
    ext.resize(n);
    for (const auto& e : ext) info.extensions.emplace_back(e.extensionName);

    auto create = typed<XrInstanceCreateInfo>(XR_TYPE_INSTANCE_CREATE_INFO);
    std::strncpy(create.applicationInfo.applicationName, "vergence xr-info", XR_MAX_APPLICATION_NAME_SIZE - 1);
    std::strncpy(create.applicationInfo.engineName, "Vergence", XR_MAX_ENGINE_NAME_SIZE - 1);
    create.applicationInfo.engineVersion =
        static_cast<std::uint32_t>(kVersionMajor << 16 | kVersionMinor << 8 | kVersionPatch);
    create.applicationInfo.apiVersion = XR_MAKE_VERSION(1, 0, 0);
    Instance instance;
    if (XrResult r =
            [&] {
                const QuietLoader quiet;
                return xrCreateInstance(&create, &instance.handle);
            }();
        XR_FAILED(r)) {
        instance.handle = XR_NULL_HANDLE;
        return xr_error("xrCreateInstance", r);
    }
    auto props = typed<XrInstanceProperties>(XR_TYPE_INSTANCE_PROPERTIES);
    if (XrResult r = xrGetInstanceProperties(instance.handle, &props); XR_FAILED(r))
        return xr_error("xrGetInstanceProperties", r);
    info.runtime_name = props.runtimeName;
    info.runtime_version = xr_version_text(props.runtimeVersion);

    auto get = typed<XrSystemGetInfo>(XR_TYPE_SYSTEM_GET_INFO);
    get.formFactor = XR_FORM_FACTOR_HEAD_MOUNTED_DISPLAY;
    XrSystemId system = XR_NULL_SYSTEM_ID;
    if (XrResult r = xrGetSystem(instance.handle, &get, &system); XR_FAILED(r)) return xr_error("xrGetSystem", r);
    auto sp = typed<XrSystemProperties>(XR_TYPE_SYSTEM_PROPERTIES);
    if (XrResult r = xrGetSystemProperties(instance.handle, system, &sp); XR_FAILED(r))
        return xr_error("xrGetSystemProperties", r);
    info.system_name = sp.systemName;
    info.vendor_id = sp.vendorId;
    info.max_layers = sp.graphicsProperties.maxLayerCount;
    info.max_swapchain_width = sp.graphicsProperties.maxSwapchainImageWidth;
    info.max_swapchain_height = sp.graphicsProperties.maxSwapchainImageHeight;
    info.orientation_tracking = sp.trackingProperties.orientationTracking == XR_TRUE;
    info.position_tracking = sp.trackingProperties.positionTracking == XR_TRUE;

    if (XrResult r = xrEnumerateViewConfigurations(instance.handle, system, 0, &n, nullptr); XR_FAILED(r))
        return xr_error("xrEnumerateViewConfigurations", r);
    std::vector<XrViewConfigurationType> types(n);
    if (XrResult r = xrEnumerateViewConfigurations(instance.handle, system, n, &n, types.data()); XR_FAILED(r))
        return xr_error("xrEnumerateViewConfigurations", r);
    types.resize(n);
    if (types.empty()) return Error{"the OpenXR runtime offers no view configuration for its head-mounted display"};
    const XrViewConfigurationType type =
        std::find(types.begin(), types.end(), XR_VIEW_CONFIGURATION_TYPE_PRIMARY_STEREO) != types.end()
            ? XR_VIEW_CONFIGURATION_TYPE_PRIMARY_STEREO
            : types.front();
    info.view_configuration = view_configuration_name(type);

    if (XrResult r = xrEnumerateViewConfigurationViews(instance.handle, system, type, 0, &n, nullptr); XR_FAILED(r))
        return xr_error("xrEnumerateViewConfigurationViews", r);
    std::vector<XrViewConfigurationView> views(n, typed<XrViewConfigurationView>(XR_TYPE_VIEW_CONFIGURATION_VIEW));
    if (XrResult r = xrEnumerateViewConfigurationViews(instance.handle, system, type, n, &n, views.data());
        XR_FAILED(r))
        return xr_error("xrEnumerateViewConfigurationViews", r);
    views.resize(n);
    for (const auto& v : views)
        info.views.push_back({v.recommendedImageRectWidth, v.recommendedImageRectHeight, v.maxImageRectWidth,
                              v.maxImageRectHeight, v.recommendedSwapchainSampleCount, v.maxSwapchainSampleCount});

    if (XrResult r = xrEnumerateEnvironmentBlendModes(instance.handle, system, type, 0, &n, nullptr); XR_FAILED(r))
        return xr_error("xrEnumerateEnvironmentBlendModes", r);
    std::vector<XrEnvironmentBlendMode> modes(n);
    if (XrResult r = xrEnumerateEnvironmentBlendModes(instance.handle, system, type, n, &n, modes.data()); XR_FAILED(r))
        return xr_error("xrEnumerateEnvironmentBlendModes", r);
    modes.resize(n);
    for (XrEnvironmentBlendMode m : modes) info.blend_modes.push_back(blend_mode_name(m));
    return info;
}

}  // namespace vergence::runtime
