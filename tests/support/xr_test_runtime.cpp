// Vergence's OpenXR test runtime: a shared library the Khronos loader loads through a runtime
// manifest (XR_RUNTIME_JSON), written from the OpenXR 1.0 specification and the loader's
// runtime interface (docs/OPENXR.md), not from Vergence's client code. It serves one simulated
// head-mounted display whose properties come from a JSON file named by
// VERGENCE_XR_TEST_CONFIG (defaults below when unset):
//
//   {"runtime_name": "...", "runtime_version": [1, 2, 3], "system_name": "...", "vendor_id": 42,
//    "max_layers": 16, "max_swapchain_width": 4096, "max_swapchain_height": 4096,
//    "orientation_tracking": true, "position_tracking": true,
//    "views": [{"recommended_width": ..., "recommended_height": ..., "max_width": ...,
//               "max_height": ..., "recommended_samples": 1, "max_samples": 1}, {...}],
//    "blend_modes": ["opaque"], "extensions": ["XR_KHR_opengl_enable", ...],
//    "fail_create_instance": false, "no_hmd": false}
//
// What it implements so far: negotiation, instance creation and properties, the system and its
// view configuration, blend modes. Any other function is XR_ERROR_FUNCTION_UNSUPPORTED.
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <string>
#include <vector>

#include <openxr/openxr.h>
#include <nlohmann/json.hpp>

namespace {

// The loader's runtime interface (the OpenXR loader specification, "Runtime Interface
// Negotiation"; Debian's 1.0.20 headers do not ship it, docs/OPENXR.md 1.3).
enum XrLoaderInterfaceStructs {
    XR_LOADER_INTERFACE_STRUCT_UNINTIALIZED = 0,
    XR_LOADER_INTERFACE_STRUCT_LOADER_INFO = 1,
    XR_LOADER_INTERFACE_STRUCT_API_LAYER_REQUEST = 2,
    XR_LOADER_INTERFACE_STRUCT_RUNTIME_REQUEST = 3,
};
constexpr std::uint32_t kLoaderInfoStructVersion = 1, kRuntimeInfoStructVersion = 1, kLoaderRuntimeVersion = 1;

struct NegotiateLoaderInfo {
    XrLoaderInterfaceStructs structType;
    std::uint32_t structVersion;
    std::size_t structSize;
    std::uint32_t minInterfaceVersion, maxInterfaceVersion;
    XrVersion minApiVersion, maxApiVersion;
};
struct NegotiateRuntimeRequest {
    XrLoaderInterfaceStructs structType;
    std::uint32_t structVersion;
    std::size_t structSize;
    std::uint32_t runtimeInterfaceVersion;
    XrVersion runtimeApiVersion;
    PFN_xrGetInstanceProcAddr getInstanceProcAddr;
};

struct View {
    std::uint32_t recommended_width = 1280, recommended_height = 1440, max_width = 2560, max_height = 2880;
    std::uint32_t recommended_samples = 1, max_samples = 1;
};

struct Config {
    std::string runtime_name = "Vergence test runtime";
    XrVersion runtime_version = XR_MAKE_VERSION(0, 1, 0);
    std::string system_name = "Vergence simulated HMD";
    std::uint32_t vendor_id = 0;
    std::uint32_t max_layers = 16, max_swapchain_width = 4096, max_swapchain_height = 4096;
    bool orientation_tracking = true, position_tracking = true;
    std::vector<View> views{View{}, View{}};
    std::vector<XrEnvironmentBlendMode> blend_modes{XR_ENVIRONMENT_BLEND_MODE_OPAQUE};
    std::vector<std::string> extensions{"XR_KHR_opengl_enable", "XR_MNDX_egl_enable", "XR_KHR_convert_timespec_time",
                                        "XR_KHR_composition_layer_depth"};
    bool fail_create_instance = false, no_hmd = false;
};

XrEnvironmentBlendMode blend_mode(const std::string& name) {
    if (name == "additive") return XR_ENVIRONMENT_BLEND_MODE_ADDITIVE;
    if (name == "alpha_blend") return XR_ENVIRONMENT_BLEND_MODE_ALPHA_BLEND;
    return XR_ENVIRONMENT_BLEND_MODE_OPAQUE;
}

// The configuration, read once; a file that cannot be read or parsed leaves the defaults (the
// tests that use a file check what they get).
const Config& config() {
    static const Config loaded = [] {
        Config c;
        const char* path = std::getenv("VERGENCE_XR_TEST_CONFIG");
        if (!path || !*path) return c;
        std::ifstream in(path);
        const nlohmann::json j = nlohmann::json::parse(in, nullptr, false);
        if (j.is_discarded() || !j.is_object()) return c;
        c.runtime_name = j.value("runtime_name", c.runtime_name);
        if (j.contains("runtime_version")) {
            const auto& v = j["runtime_version"];
            c.runtime_version =
                XR_MAKE_VERSION(v[0].get<std::uint64_t>(), v[1].get<std::uint64_t>(), v[2].get<std::uint64_t>());
        }
        c.system_name = j.value("system_name", c.system_name);
        c.vendor_id = j.value("vendor_id", c.vendor_id);
        c.max_layers = j.value("max_layers", c.max_layers);
        c.max_swapchain_width = j.value("max_swapchain_width", c.max_swapchain_width);
        c.max_swapchain_height = j.value("max_swapchain_height", c.max_swapchain_height);
        c.orientation_tracking = j.value("orientation_tracking", c.orientation_tracking);
        c.position_tracking = j.value("position_tracking", c.position_tracking);
        if (j.contains("views")) {
            c.views.clear();
            for (const auto& v : j["views"]) {
                View w;
                w.recommended_width = v.value("recommended_width", w.recommended_width);
                w.recommended_height = v.value("recommended_height", w.recommended_height);
                w.max_width = v.value("max_width", w.max_width);
                w.max_height = v.value("max_height", w.max_height);
                w.recommended_samples = v.value("recommended_samples", w.recommended_samples);
                w.max_samples = v.value("max_samples", w.max_samples);
                c.views.push_back(w);
            }
        }
        if (j.contains("blend_modes")) {
            c.blend_modes.clear();
            for (const auto& m : j["blend_modes"]) c.blend_modes.push_back(blend_mode(m.get<std::string>()));
        }
        if (j.contains("extensions")) c.extensions = j["extensions"].get<std::vector<std::string>>();
        c.fail_create_instance = j.value("fail_create_instance", false);
        c.no_hmd = j.value("no_hmd", false);
        return c;
    }();
    return loaded;
}

// One instance at a time (the 1.0.20 loader allows no more); its handle is this object's address.
struct Instance {
    bool live = false;
    std::vector<std::string> enabled;
};
Instance g_instance;
constexpr XrSystemId kSystemId = 1;

XrInstance handle() { return reinterpret_cast<XrInstance>(&g_instance); }
bool valid(XrInstance i) { return i == handle() && g_instance.live; }

// The checks every system query starts with: a live instance, our system.
XrResult check_system(XrInstance instance, XrSystemId system) {
    if (!valid(instance)) return XR_ERROR_HANDLE_INVALID;
    return system == kSystemId ? XR_SUCCESS : XR_ERROR_SYSTEM_INVALID;
}

// The two-call idiom (specification 2.11, "Buffer Size Parameters"): capacity 0 asks for the
// count; a smaller capacity than needed is XR_ERROR_SIZE_INSUFFICIENT.
template <class T, class Fill>
XrResult two_call(std::uint32_t capacity, std::uint32_t* count, T* out, std::size_t n, Fill fill) {
    if (!count) return XR_ERROR_VALIDATION_FAILURE;
    *count = static_cast<std::uint32_t>(n);
    if (capacity == 0) return XR_SUCCESS;
    if (capacity < n || !out) return XR_ERROR_SIZE_INSUFFICIENT;
    for (std::size_t i = 0; i < n; ++i) fill(out[i], i);
    return XR_SUCCESS;
}

void copy_name(char* dst, std::size_t size, const std::string& s) {
    std::strncpy(dst, s.c_str(), size - 1);
    dst[size - 1] = '\0';
}

XRAPI_ATTR XrResult XRAPI_CALL EnumerateInstanceExtensionProperties(const char* layer, std::uint32_t capacity,
                                                                    std::uint32_t* count,
                                                                    XrExtensionProperties* props) {
    if (layer && *layer) return XR_ERROR_API_LAYER_NOT_PRESENT;
    const auto& ext = config().extensions;
    return two_call(capacity, count, props, ext.size(), [&](XrExtensionProperties& p, std::size_t i) {
        if (p.type != XR_TYPE_EXTENSION_PROPERTIES) return;
        copy_name(p.extensionName, sizeof p.extensionName, ext[i]);
        p.extensionVersion = 1;
    });
}

XRAPI_ATTR XrResult XRAPI_CALL CreateInstance(const XrInstanceCreateInfo* info, XrInstance* instance) {
    if (!info || !instance || info->type != XR_TYPE_INSTANCE_CREATE_INFO) return XR_ERROR_VALIDATION_FAILURE;
    if (config().fail_create_instance) return XR_ERROR_RUNTIME_FAILURE;
    if (g_instance.live) return XR_ERROR_LIMIT_REACHED;
    std::vector<std::string> enabled;
    for (std::uint32_t i = 0; i < info->enabledExtensionCount; ++i) {
        const std::string name = info->enabledExtensionNames[i];
        bool offered = false;
        for (const auto& e : config().extensions) offered = offered || e == name;
        // The loader's own XR_EXT_debug_utils reaches the runtime too.
        if (!offered && name != "XR_EXT_debug_utils") return XR_ERROR_EXTENSION_NOT_PRESENT;
        enabled.push_back(name);
    }
    g_instance = {true, std::move(enabled)};
    *instance = handle();
    return XR_SUCCESS;
}

XRAPI_ATTR XrResult XRAPI_CALL DestroyInstance(XrInstance instance) {
    if (!valid(instance)) return XR_ERROR_HANDLE_INVALID;
    g_instance = {};
    return XR_SUCCESS;
}

XRAPI_ATTR XrResult XRAPI_CALL GetInstanceProperties(XrInstance instance, XrInstanceProperties* props) {
    if (!valid(instance)) return XR_ERROR_HANDLE_INVALID;
    if (!props || props->type != XR_TYPE_INSTANCE_PROPERTIES) return XR_ERROR_VALIDATION_FAILURE;
    props->runtimeVersion = config().runtime_version;
    copy_name(props->runtimeName, sizeof props->runtimeName, config().runtime_name);
    return XR_SUCCESS;
}

XRAPI_ATTR XrResult XRAPI_CALL GetSystem(XrInstance instance, const XrSystemGetInfo* info, XrSystemId* system) {
    if (!valid(instance)) return XR_ERROR_HANDLE_INVALID;
    if (!info || !system || info->type != XR_TYPE_SYSTEM_GET_INFO) return XR_ERROR_VALIDATION_FAILURE;
    if (info->formFactor != XR_FORM_FACTOR_HEAD_MOUNTED_DISPLAY) return XR_ERROR_FORM_FACTOR_UNSUPPORTED;
    if (config().no_hmd) return XR_ERROR_FORM_FACTOR_UNAVAILABLE;
    *system = kSystemId;
    return XR_SUCCESS;
}

XRAPI_ATTR XrResult XRAPI_CALL GetSystemProperties(XrInstance instance, XrSystemId system, XrSystemProperties* p) {
    if (XrResult r = check_system(instance, system); XR_FAILED(r)) return r;
    if (!p || p->type != XR_TYPE_SYSTEM_PROPERTIES) return XR_ERROR_VALIDATION_FAILURE;
    const Config& c = config();
    p->systemId = kSystemId;
    p->vendorId = c.vendor_id;
    copy_name(p->systemName, sizeof p->systemName, c.system_name);
    p->graphicsProperties.maxSwapchainImageWidth = c.max_swapchain_width;
    p->graphicsProperties.maxSwapchainImageHeight = c.max_swapchain_height;
    p->graphicsProperties.maxLayerCount = c.max_layers;
    p->trackingProperties.orientationTracking = c.orientation_tracking ? XR_TRUE : XR_FALSE;
    p->trackingProperties.positionTracking = c.position_tracking ? XR_TRUE : XR_FALSE;
    return XR_SUCCESS;
}

XrViewConfigurationType view_configuration() {
    return config().views.size() == 1 ? XR_VIEW_CONFIGURATION_TYPE_PRIMARY_MONO
                                      : XR_VIEW_CONFIGURATION_TYPE_PRIMARY_STEREO;
}

XRAPI_ATTR XrResult XRAPI_CALL EnumerateViewConfigurations(XrInstance instance, XrSystemId system,
                                                           std::uint32_t capacity, std::uint32_t* count,
                                                           XrViewConfigurationType* types) {
    if (XrResult r = check_system(instance, system); XR_FAILED(r)) return r;
    return two_call(capacity, count, types, 1,
                    [](XrViewConfigurationType& t, std::size_t) { t = view_configuration(); });
}

XRAPI_ATTR XrResult XRAPI_CALL EnumerateViewConfigurationViews(XrInstance instance, XrSystemId system,
                                                               XrViewConfigurationType type, std::uint32_t capacity,
                                                               std::uint32_t* count, XrViewConfigurationView* views) {
    if (XrResult r = check_system(instance, system); XR_FAILED(r)) return r;
    if (type != view_configuration()) return XR_ERROR_VIEW_CONFIGURATION_TYPE_UNSUPPORTED;
    const auto& v = config().views;
    if (capacity && views)
        for (std::uint32_t i = 0; i < capacity && i < v.size(); ++i)
            if (views[i].type != XR_TYPE_VIEW_CONFIGURATION_VIEW) return XR_ERROR_VALIDATION_FAILURE;
    return two_call(capacity, count, views, v.size(), [&](XrViewConfigurationView& out, std::size_t i) {
        out.recommendedImageRectWidth = v[i].recommended_width;
        out.recommendedImageRectHeight = v[i].recommended_height;
        out.maxImageRectWidth = v[i].max_width;
        out.maxImageRectHeight = v[i].max_height;
        out.recommendedSwapchainSampleCount = v[i].recommended_samples;
        out.maxSwapchainSampleCount = v[i].max_samples;
    });
}

XRAPI_ATTR XrResult XRAPI_CALL EnumerateEnvironmentBlendModes(XrInstance instance, XrSystemId system,
                                                              XrViewConfigurationType type, std::uint32_t capacity,
                                                              std::uint32_t* count, XrEnvironmentBlendMode* modes) {
    if (XrResult r = check_system(instance, system); XR_FAILED(r)) return r;
    if (type != view_configuration()) return XR_ERROR_VIEW_CONFIGURATION_TYPE_UNSUPPORTED;
    const auto& m = config().blend_modes;
    return two_call(capacity, count, modes, m.size(), [&](XrEnvironmentBlendMode& out, std::size_t i) { out = m[i]; });
}

XRAPI_ATTR XrResult XRAPI_CALL GetInstanceProcAddr(XrInstance instance, const char* name,
                                                   PFN_xrVoidFunction* function) {
    if (!name || !function) return XR_ERROR_VALIDATION_FAILURE;
    *function = nullptr;
    const std::string n = name;
    auto give = [&](auto f) {
        *function = reinterpret_cast<PFN_xrVoidFunction>(f);
        return XR_SUCCESS;
    };
    // Valid with no instance (specification, xrGetInstanceProcAddr).
    if (n == "xrGetInstanceProcAddr") return give(&GetInstanceProcAddr);
    if (n == "xrEnumerateInstanceExtensionProperties") return give(&EnumerateInstanceExtensionProperties);
    if (n == "xrCreateInstance") return give(&CreateInstance);
    if (n == "xrEnumerateApiLayerProperties") return XR_ERROR_FUNCTION_UNSUPPORTED;  // the loader's own
    if (instance == XR_NULL_HANDLE) return XR_ERROR_HANDLE_INVALID;
    if (!valid(instance)) return XR_ERROR_HANDLE_INVALID;
    if (n == "xrDestroyInstance") return give(&DestroyInstance);
    if (n == "xrGetInstanceProperties") return give(&GetInstanceProperties);
    if (n == "xrGetSystem") return give(&GetSystem);
    if (n == "xrGetSystemProperties") return give(&GetSystemProperties);
    if (n == "xrEnumerateViewConfigurations") return give(&EnumerateViewConfigurations);
    if (n == "xrEnumerateViewConfigurationViews") return give(&EnumerateViewConfigurationViews);
    if (n == "xrEnumerateEnvironmentBlendModes") return give(&EnumerateEnvironmentBlendModes);
    return XR_ERROR_FUNCTION_UNSUPPORTED;
}

}  // namespace

// The one symbol the loader looks up (the loader specification, "Runtime Interface
// Negotiation"): check what the loader offers, answer with interface version 1, API 1.0.
extern "C" __attribute__((visibility("default"))) XrResult xrNegotiateLoaderRuntimeInterface(
    const NegotiateLoaderInfo* info, NegotiateRuntimeRequest* request) {
    if (!info || !request) return XR_ERROR_INITIALIZATION_FAILED;
    if (info->structType != XR_LOADER_INTERFACE_STRUCT_LOADER_INFO || info->structVersion != kLoaderInfoStructVersion ||
        info->structSize != sizeof(NegotiateLoaderInfo))
        return XR_ERROR_INITIALIZATION_FAILED;
    if (request->structType != XR_LOADER_INTERFACE_STRUCT_RUNTIME_REQUEST ||
        request->structVersion != kRuntimeInfoStructVersion || request->structSize != sizeof(NegotiateRuntimeRequest))
        return XR_ERROR_INITIALIZATION_FAILED;
    if (info->minInterfaceVersion > kLoaderRuntimeVersion || info->maxInterfaceVersion < kLoaderRuntimeVersion)
        return XR_ERROR_INITIALIZATION_FAILED;
    const XrVersion api = XR_MAKE_VERSION(1, 0, 20);
    if (api < info->minApiVersion || api > info->maxApiVersion) return XR_ERROR_INITIALIZATION_FAILED;
    request->runtimeInterfaceVersion = kLoaderRuntimeVersion;
    request->runtimeApiVersion = api;
    request->getInstanceProcAddr = &GetInstanceProcAddr;
    return XR_SUCCESS;
}
