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
//    "fail_create_instance": false, "no_hmd": false,
//    "display_period_ns": 11111111, "time_offset_ns": 1000000000000,
//    "fov": [[left, right, up, down], [...]] (radians, per view), "ipd_m": 0.064,
//    "head": {"position": [x, y, z], "orientation": [x, y, z, w]} (in LOCAL space),
//    "exit_after_frames": -1, "loss_after_frames": -1}
//
// What it implements so far: negotiation, instance creation and properties, the system and its
// view configuration, blend modes; XR_KHR_opengl_enable's graphics requirements and a session
// on an EGL (XR_MNDX_egl_enable) or Xlib binding, its state machine and events, reference
// spaces, views, frame timing (virtual: xrWaitFrame does not block; each frame's predicted
// display time is the previous one's plus the period, XrTime being CLOCK_MONOTONIC plus an
// offset), XR_KHR_convert_timespec_time, swapchains of GL textures made in the application's
// context (through the EGL binding's getProcAddress), and frames with a projection layer,
// whose views' images it reads back into files when VERGENCE_XR_TEST_DUMP names a folder. Any
// other function is XR_ERROR_FUNCTION_UNSUPPORTED.
#include <time.h>

#include <algorithm>
#include <array>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <deque>
#include <fstream>
#include <string>
#include <vector>

#include <EGL/egl.h>
#include <GL/glcorearb.h>
#include <nlohmann/json.hpp>

// openxr_platform.h declares the parts its includer asks for.
#define XR_USE_TIMESPEC
#define XR_USE_GRAPHICS_API_OPENGL
#define XR_USE_PLATFORM_EGL
#include <openxr/openxr.h>
#include <openxr/openxr_platform.h>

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
    std::int64_t display_period_ns = 11111111, time_offset_ns = 1000000000000;
    // Asymmetric, as a real headset's: each eye sees more to its own side.
    std::vector<std::array<float, 4>> fov{{-0.90f, 0.75f, 0.80f, -0.85f}, {-0.75f, 0.90f, 0.80f, -0.85f}};
    float ipd_m = 0.064f;
    std::array<float, 3> head_position{0.0f, 1.6f, 0.0f};
    std::array<float, 4> head_orientation{0.0f, 0.0f, 0.0f, 1.0f};
    int exit_after_frames = -1, loss_after_frames = -1;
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
        c.display_period_ns = j.value("display_period_ns", c.display_period_ns);
        c.time_offset_ns = j.value("time_offset_ns", c.time_offset_ns);
        if (j.contains("fov")) c.fov = j["fov"].get<std::vector<std::array<float, 4>>>();
        c.ipd_m = j.value("ipd_m", c.ipd_m);
        if (j.contains("head")) {
            c.head_position = j["head"].value("position", c.head_position);
            c.head_orientation = j["head"].value("orientation", c.head_orientation);
        }
        c.exit_after_frames = j.value("exit_after_frames", -1);
        c.loss_after_frames = j.value("loss_after_frames", -1);
        return c;
    }();
    return loaded;
}

// One instance at a time (the 1.0.20 loader allows no more); its handle is this object's address.
struct Instance {
    bool live = false;
    std::vector<std::string> enabled;
    bool graphics_requirements_asked = false;  // xrGetOpenGLGraphicsRequirementsKHR, before a session
    std::deque<XrEventDataBuffer> events;  // in the order they happened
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
    g_instance = {};
    g_instance.live = true;
    g_instance.enabled = std::move(enabled);
    *instance = handle();
    return XR_SUCCESS;
}

void reset_sessions();  // what an instance's end takes with it (below)

XRAPI_ATTR XrResult XRAPI_CALL DestroyInstance(XrInstance instance) {
    if (!valid(instance)) return XR_ERROR_HANDLE_INVALID;
    g_instance = {};
    reset_sessions();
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

bool enabled(const char* extension) {
    for (const auto& e : g_instance.enabled)
        if (e == extension) return true;
    return false;
}

// ---- time: XrTime is CLOCK_MONOTONIC plus the configured offset (never equal to it, so a
// client that mistakes one for the other is caught) ----
XrTime monotonic_now() {
    timespec ts{};
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return static_cast<XrTime>(ts.tv_sec) * 1000000000 + ts.tv_nsec + config().time_offset_ns;
}

XRAPI_ATTR XrResult XRAPI_CALL ConvertTimespecTimeToTime(XrInstance instance, const timespec* ts, XrTime* time) {
    if (!valid(instance)) return XR_ERROR_HANDLE_INVALID;
    if (!enabled("XR_KHR_convert_timespec_time")) return XR_ERROR_FUNCTION_UNSUPPORTED;
    if (!ts || !time) return XR_ERROR_VALIDATION_FAILURE;
    *time = static_cast<XrTime>(ts->tv_sec) * 1000000000 + ts->tv_nsec + config().time_offset_ns;
    return XR_SUCCESS;
}

XRAPI_ATTR XrResult XRAPI_CALL ConvertTimeToTimespecTime(XrInstance instance, XrTime time, timespec* ts) {
    if (!valid(instance)) return XR_ERROR_HANDLE_INVALID;
    if (!enabled("XR_KHR_convert_timespec_time")) return XR_ERROR_FUNCTION_UNSUPPORTED;
    if (!ts) return XR_ERROR_VALIDATION_FAILURE;
    if (time <= 0) return XR_ERROR_TIME_INVALID;
    const XrTime mono = time - config().time_offset_ns;
    ts->tv_sec = static_cast<time_t>(mono / 1000000000);
    ts->tv_nsec = static_cast<long>(mono % 1000000000);
    return XR_SUCCESS;
}

XRAPI_ATTR XrResult XRAPI_CALL GetOpenGLGraphicsRequirements(XrInstance instance, XrSystemId system,
                                                             XrGraphicsRequirementsOpenGLKHR* req) {
    if (XrResult r = check_system(instance, system); XR_FAILED(r)) return r;
    if (!enabled("XR_KHR_opengl_enable")) return XR_ERROR_FUNCTION_UNSUPPORTED;
    if (!req || req->type != XR_TYPE_GRAPHICS_REQUIREMENTS_OPENGL_KHR) return XR_ERROR_VALIDATION_FAILURE;
    req->minApiVersionSupported = XR_MAKE_VERSION(3, 3, 0);
    req->maxApiVersionSupported = XR_MAKE_VERSION(4, 6, 0);
    g_instance.graphics_requirements_asked = true;
    return XR_SUCCESS;
}

// ---- the session: one at a time, its state machine as the specification's "Session
// Lifecycle" orders it ----
struct Session {
    bool live = false;
    XrSessionState state = XR_SESSION_STATE_UNKNOWN;
    bool running = false;  // between xrBeginSession and xrEndSession
    bool exit_requested = false;  // xrRequestExitSession, or the runtime's own exit
    bool lost = false;
    bool synchronized = false;  // the states after READY were reached
    bool waited = false, begun = false;  // the frame in flight: xrWaitFrame, then xrBeginFrame
    XrTime predicted = 0;  // of the last xrWaitFrame
    int frames_ended = 0;
};
Session g_session;
XrSession session_handle() { return reinterpret_cast<XrSession>(&g_session); }
bool valid(XrSession s) { return s == session_handle() && g_session.live; }

void enter(XrSessionState state) {
    g_session.state = state;
    XrEventDataBuffer buffer{};
    auto* e = reinterpret_cast<XrEventDataSessionStateChanged*>(&buffer);
    e->type = XR_TYPE_EVENT_DATA_SESSION_STATE_CHANGED;
    e->session = session_handle();
    e->state = state;
    e->time = monotonic_now();
    g_instance.events.push_back(buffer);
}

// From a running state down to STOPPING, one state at a time (FOCUSED, VISIBLE,
// SYNCHRONIZED, STOPPING).
void stop() {
    if (g_session.state == XR_SESSION_STATE_FOCUSED) enter(XR_SESSION_STATE_VISIBLE);
    if (g_session.state == XR_SESSION_STATE_VISIBLE) enter(XR_SESSION_STATE_SYNCHRONIZED);
    if (g_session.state == XR_SESSION_STATE_SYNCHRONIZED || g_session.state == XR_SESSION_STATE_READY)
        enter(XR_SESSION_STATE_STOPPING);
}

// A failure while the session is being lost: XR_SESSION_LOSS_PENDING, then lost.
XrResult session_check(XrSession s) {
    if (!valid(s)) return XR_ERROR_HANDLE_INVALID;
    if (g_session.lost) return XR_ERROR_SESSION_LOST;
    return XR_SUCCESS;
}

template <class T>
const T* find_in_chain(const void* next, XrStructureType type) {
    for (auto* p = static_cast<const XrBaseInStructure*>(next); p; p = p->next)
        if (p->type == type) return reinterpret_cast<const T*>(p);
    return nullptr;
}

// Swapchains and what xrEndFrame does with their images (below, after the spaces).
bool load_gl(PFNEGLGETPROCADDRESSPROC get);
XrResult check_layer(const XrCompositionLayerBaseHeader* base);
void dump(const XrCompositionLayerProjection& layer, int frame);

XRAPI_ATTR XrResult XRAPI_CALL CreateSession(XrInstance instance, const XrSessionCreateInfo* info, XrSession* out) {
    if (!valid(instance)) return XR_ERROR_HANDLE_INVALID;
    if (!info || !out || info->type != XR_TYPE_SESSION_CREATE_INFO) return XR_ERROR_VALIDATION_FAILURE;
    if (XrResult r = check_system(instance, info->systemId); XR_FAILED(r)) return r;
    if (g_session.live) return XR_ERROR_LIMIT_REACHED;
    // XR_KHR_opengl_enable: the requirements must have been asked for first.
    if (!g_instance.graphics_requirements_asked) return XR_ERROR_GRAPHICS_REQUIREMENTS_CALL_MISSING;
    const auto* egl = find_in_chain<XrGraphicsBindingEGLMNDX>(info->next, XR_TYPE_GRAPHICS_BINDING_EGL_MNDX);
    const auto* xlib = find_in_chain<XrBaseInStructure>(info->next, XR_TYPE_GRAPHICS_BINDING_OPENGL_XLIB_KHR);
    if (egl && (!enabled("XR_MNDX_egl_enable") || !egl->getProcAddress || !egl->display || !egl->context))
        return XR_ERROR_GRAPHICS_DEVICE_INVALID;
    if (!egl && !xlib) return XR_ERROR_GRAPHICS_DEVICE_INVALID;
    // The Xlib binding's context is GLX: its functions come through the EGL loader's
    // eglGetProcAddress only with the EGL binding; an Xlib session gets no swapchains here.
    if (egl && !load_gl(egl->getProcAddress)) return XR_ERROR_GRAPHICS_DEVICE_INVALID;
    g_session = {};
    g_session.live = true;
    *out = session_handle();
    enter(XR_SESSION_STATE_IDLE);
    enter(XR_SESSION_STATE_READY);
    return XR_SUCCESS;
}

XRAPI_ATTR XrResult XRAPI_CALL DestroySession(XrSession s) {
    if (!valid(s)) return XR_ERROR_HANDLE_INVALID;
    g_session = {};
    return XR_SUCCESS;
}

XRAPI_ATTR XrResult XRAPI_CALL BeginSession(XrSession s, const XrSessionBeginInfo* info) {
    if (XrResult r = session_check(s); XR_FAILED(r)) return r;
    if (!info || info->type != XR_TYPE_SESSION_BEGIN_INFO) return XR_ERROR_VALIDATION_FAILURE;
    if (g_session.running) return XR_ERROR_SESSION_RUNNING;
    if (g_session.state != XR_SESSION_STATE_READY) return XR_ERROR_SESSION_NOT_READY;
    if (info->primaryViewConfigurationType != view_configuration()) return XR_ERROR_VIEW_CONFIGURATION_TYPE_UNSUPPORTED;
    g_session.running = true;
    g_session.waited = g_session.begun = false;
    return XR_SUCCESS;
}

XRAPI_ATTR XrResult XRAPI_CALL EndSession(XrSession s) {
    if (XrResult r = session_check(s); XR_FAILED(r)) return r;
    if (!g_session.running) return XR_ERROR_SESSION_NOT_RUNNING;
    if (g_session.state != XR_SESSION_STATE_STOPPING) return XR_ERROR_SESSION_NOT_STOPPING;
    g_session.running = false;
    g_session.synchronized = false;
    enter(XR_SESSION_STATE_IDLE);
    enter(g_session.exit_requested ? XR_SESSION_STATE_EXITING : XR_SESSION_STATE_READY);
    return XR_SUCCESS;
}

XRAPI_ATTR XrResult XRAPI_CALL RequestExitSession(XrSession s) {
    if (XrResult r = session_check(s); XR_FAILED(r)) return r;
    if (!g_session.running) return XR_ERROR_SESSION_NOT_RUNNING;
    g_session.exit_requested = true;
    stop();
    return XR_SUCCESS;
}

XRAPI_ATTR XrResult XRAPI_CALL PollEvent(XrInstance instance, XrEventDataBuffer* buffer) {
    if (!valid(instance)) return XR_ERROR_HANDLE_INVALID;
    if (!buffer || buffer->type != XR_TYPE_EVENT_DATA_BUFFER) return XR_ERROR_VALIDATION_FAILURE;
    if (g_instance.events.empty()) return XR_EVENT_UNAVAILABLE;
    *buffer = g_instance.events.front();
    g_instance.events.pop_front();
    return XR_SUCCESS;
}

XRAPI_ATTR XrResult XRAPI_CALL WaitFrame(XrSession s, const XrFrameWaitInfo* info, XrFrameState* state) {
    if (XrResult r = session_check(s); XR_FAILED(r)) return r;
    if ((info && info->type != XR_TYPE_FRAME_WAIT_INFO) || !state || state->type != XR_TYPE_FRAME_STATE)
        return XR_ERROR_VALIDATION_FAILURE;
    if (!g_session.running) return XR_ERROR_SESSION_NOT_RUNNING;
    // Virtual pacing: no wait; the first frame is shown two periods from now.
    const XrDuration period = config().display_period_ns;
    g_session.predicted = g_session.predicted == 0 ? monotonic_now() + 2 * period : g_session.predicted + period;
    g_session.waited = true;
    if (!g_session.synchronized && !g_session.exit_requested) {
        g_session.synchronized = true;
        enter(XR_SESSION_STATE_SYNCHRONIZED);
        enter(XR_SESSION_STATE_VISIBLE);
        enter(XR_SESSION_STATE_FOCUSED);
    }
    state->predictedDisplayTime = g_session.predicted;
    state->predictedDisplayPeriod = period;
    state->shouldRender = g_session.state == XR_SESSION_STATE_VISIBLE || g_session.state == XR_SESSION_STATE_FOCUSED;
    return XR_SUCCESS;
}

XRAPI_ATTR XrResult XRAPI_CALL BeginFrame(XrSession s, const XrFrameBeginInfo* info) {
    if (XrResult r = session_check(s); XR_FAILED(r)) return r;
    if (info && info->type != XR_TYPE_FRAME_BEGIN_INFO) return XR_ERROR_VALIDATION_FAILURE;
    if (!g_session.running) return XR_ERROR_SESSION_NOT_RUNNING;
    if (!g_session.waited) return XR_ERROR_CALL_ORDER_INVALID;
    g_session.waited = false;
    const bool discarded = g_session.begun;
    g_session.begun = true;
    return discarded ? XR_FRAME_DISCARDED : XR_SUCCESS;
}

XRAPI_ATTR XrResult XRAPI_CALL EndFrame(XrSession s, const XrFrameEndInfo* info) {
    if (XrResult r = session_check(s); XR_FAILED(r)) return r;
    if (!info || info->type != XR_TYPE_FRAME_END_INFO) return XR_ERROR_VALIDATION_FAILURE;
    if (!g_session.running) return XR_ERROR_SESSION_NOT_RUNNING;
    if (!g_session.begun) return XR_ERROR_CALL_ORDER_INVALID;
    if (info->displayTime <= 0) return XR_ERROR_TIME_INVALID;
    bool blend_ok = false;
    for (XrEnvironmentBlendMode m : config().blend_modes) blend_ok = blend_ok || m == info->environmentBlendMode;
    if (!blend_ok) return XR_ERROR_ENVIRONMENT_BLEND_MODE_UNSUPPORTED;
    if (info->layerCount > config().max_layers) return XR_ERROR_LAYER_LIMIT_EXCEEDED;
    for (std::uint32_t l = 0; l < info->layerCount; ++l)
        if (XrResult r = check_layer(info->layers ? info->layers[l] : nullptr); XR_FAILED(r)) return r;
    g_session.begun = false;
    for (std::uint32_t l = 0; l < info->layerCount; ++l)
        dump(*reinterpret_cast<const XrCompositionLayerProjection*>(info->layers[l]), g_session.frames_ended);
    ++g_session.frames_ended;
    const Config& c = config();
    if (c.exit_after_frames >= 0 && g_session.frames_ended == c.exit_after_frames && !g_session.exit_requested) {
        g_session.exit_requested = true;  // the runtime's own exit (a user quitting from its menu)
        stop();
    }
    if (c.loss_after_frames >= 0 && g_session.frames_ended == c.loss_after_frames && !g_session.lost) {
        enter(XR_SESSION_STATE_LOSS_PENDING);
        g_session.lost = true;
    }
    return XR_SUCCESS;
}

// ---- spaces and views ----
struct Space {
    XrReferenceSpaceType type;
};
std::deque<Space> g_spaces;  // addresses stay put; a destroyed space is left in place
bool valid(XrSpace s) {
    for (const Space& space : g_spaces)
        if (reinterpret_cast<XrSpace>(const_cast<Space*>(&space)) == s) return true;
    return false;
}
const Space& space_of(XrSpace s) { return *reinterpret_cast<const Space*>(s); }

void reset_swapchains();

void reset_sessions() {
    g_session = {};
    g_spaces.clear();
    reset_swapchains();
}

XRAPI_ATTR XrResult XRAPI_CALL EnumerateReferenceSpaces(XrSession s, std::uint32_t capacity, std::uint32_t* count,
                                                        XrReferenceSpaceType* types) {
    if (XrResult r = session_check(s); XR_FAILED(r)) return r;
    static const XrReferenceSpaceType kTypes[] = {XR_REFERENCE_SPACE_TYPE_VIEW, XR_REFERENCE_SPACE_TYPE_LOCAL,
                                                  XR_REFERENCE_SPACE_TYPE_STAGE};
    return two_call(capacity, count, types, 3, [](XrReferenceSpaceType& t, std::size_t i) { t = kTypes[i]; });
}

bool identity(const XrPosef& p) {
    return p.orientation.x == 0 && p.orientation.y == 0 && p.orientation.z == 0 && p.orientation.w == 1 &&
           p.position.x == 0 && p.position.y == 0 && p.position.z == 0;
}

XRAPI_ATTR XrResult XRAPI_CALL CreateReferenceSpace(XrSession s, const XrReferenceSpaceCreateInfo* info, XrSpace* out) {
    if (XrResult r = session_check(s); XR_FAILED(r)) return r;
    if (!info || !out || info->type != XR_TYPE_REFERENCE_SPACE_CREATE_INFO) return XR_ERROR_VALIDATION_FAILURE;
    if (info->referenceSpaceType != XR_REFERENCE_SPACE_TYPE_VIEW &&
        info->referenceSpaceType != XR_REFERENCE_SPACE_TYPE_LOCAL &&
        info->referenceSpaceType != XR_REFERENCE_SPACE_TYPE_STAGE)
        return XR_ERROR_REFERENCE_SPACE_UNSUPPORTED;
    if (!identity(info->poseInReferenceSpace)) return XR_ERROR_POSE_INVALID;  // only identity offsets, so far
    g_spaces.push_back({info->referenceSpaceType});
    *out = reinterpret_cast<XrSpace>(&g_spaces.back());
    return XR_SUCCESS;
}

XRAPI_ATTR XrResult XRAPI_CALL DestroySpace(XrSpace s) { return valid(s) ? XR_SUCCESS : XR_ERROR_HANDLE_INVALID; }

// The head in LOCAL (and STAGE, the same here): the configured pose. Each eye is ipd/2 along
// the head's x axis from it, looking where the head looks.
XrPosef head_pose() {
    const Config& c = config();
    XrPosef p{};
    p.orientation = {c.head_orientation[0], c.head_orientation[1], c.head_orientation[2], c.head_orientation[3]};
    p.position = {c.head_position[0], c.head_position[1], c.head_position[2]};
    return p;
}

XrVector3f rotate(const XrQuaternionf& q, const XrVector3f& v) {
    // v + 2 w (u x v) + 2 u x (u x v), u the quaternion's vector part
    const XrVector3f u{q.x, q.y, q.z};
    auto cross = [](const XrVector3f& a, const XrVector3f& b) {
        return XrVector3f{a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
    };
    const XrVector3f t = cross(u, v);
    const XrVector3f t2 = cross(u, t);
    return {v.x + 2 * q.w * t.x + 2 * t2.x, v.y + 2 * q.w * t.y + 2 * t2.y, v.z + 2 * q.w * t.z + 2 * t2.z};
}

XRAPI_ATTR XrResult XRAPI_CALL LocateViews(XrSession s, const XrViewLocateInfo* info, XrViewState* state,
                                           std::uint32_t capacity, std::uint32_t* count, XrView* views) {
    if (XrResult r = session_check(s); XR_FAILED(r)) return r;
    if (!info || info->type != XR_TYPE_VIEW_LOCATE_INFO || !state || state->type != XR_TYPE_VIEW_STATE)
        return XR_ERROR_VALIDATION_FAILURE;
    if (info->viewConfigurationType != view_configuration()) return XR_ERROR_VIEW_CONFIGURATION_TYPE_UNSUPPORTED;
    if (info->displayTime <= 0) return XR_ERROR_TIME_INVALID;
    if (!valid(info->space)) return XR_ERROR_HANDLE_INVALID;
    const Config& c = config();
    const std::size_t n = c.views.size();
    state->viewStateFlags = XR_VIEW_STATE_ORIENTATION_VALID_BIT | XR_VIEW_STATE_POSITION_VALID_BIT |
                            XR_VIEW_STATE_ORIENTATION_TRACKED_BIT | XR_VIEW_STATE_POSITION_TRACKED_BIT;
    const bool in_view = space_of(info->space).type == XR_REFERENCE_SPACE_TYPE_VIEW;
    XrPosef head = head_pose();
    if (in_view) head = XrPosef{{0, 0, 0, 1}, {0, 0, 0}};
    return two_call(capacity, count, views, n, [&](XrView& v, std::size_t i) {
        const float side = n == 1 ? 0.0f : (i == 0 ? -0.5f : 0.5f);
        const XrVector3f offset = rotate(head.orientation, {side * c.ipd_m, 0, 0});
        v.pose.orientation = head.orientation;
        v.pose.position = {head.position.x + offset.x, head.position.y + offset.y, head.position.z + offset.z};
        const auto& f = c.fov[std::min(i, c.fov.size() - 1)];
        v.fov = {f[0], f[1], f[2], f[3]};
    });
}

XRAPI_ATTR XrResult XRAPI_CALL LocateSpace(XrSpace space, XrSpace base, XrTime time, XrSpaceLocation* location) {
    if (!valid(space) || !valid(base)) return XR_ERROR_HANDLE_INVALID;
    if (!location || location->type != XR_TYPE_SPACE_LOCATION) return XR_ERROR_VALIDATION_FAILURE;
    if (time <= 0) return XR_ERROR_TIME_INVALID;
    const bool view = space_of(space).type == XR_REFERENCE_SPACE_TYPE_VIEW;
    const bool base_view = space_of(base).type == XR_REFERENCE_SPACE_TYPE_VIEW;
    location->locationFlags = XR_SPACE_LOCATION_ORIENTATION_VALID_BIT | XR_SPACE_LOCATION_POSITION_VALID_BIT |
                              XR_SPACE_LOCATION_ORIENTATION_TRACKED_BIT | XR_SPACE_LOCATION_POSITION_TRACKED_BIT;
    // LOCAL and STAGE coincide here; the VIEW space is the head.
    location->pose = view == base_view ? XrPosef{{0, 0, 0, 1}, {0, 0, 0}} : head_pose();
    if (!view && base_view) return XR_ERROR_FUNCTION_UNSUPPORTED;  // the inverse is not needed yet
    return XR_SUCCESS;
}

// ---- swapchains: GL textures made in the application's context (current on the calling
// thread, as XR_KHR_opengl_enable requires), through the binding's getProcAddress ----
struct Gl {
    PFNGLGENTEXTURESPROC GenTextures = nullptr;
    PFNGLDELETETEXTURESPROC DeleteTextures = nullptr;
    PFNGLBINDTEXTUREPROC BindTexture = nullptr;
    PFNGLTEXIMAGE2DPROC TexImage2D = nullptr;
    PFNGLGETINTEGERVPROC GetIntegerv = nullptr;
    PFNGLGENFRAMEBUFFERSPROC GenFramebuffers = nullptr;
    PFNGLDELETEFRAMEBUFFERSPROC DeleteFramebuffers = nullptr;
    PFNGLBINDFRAMEBUFFERPROC BindFramebuffer = nullptr;
    PFNGLFRAMEBUFFERTEXTURE2DPROC FramebufferTexture2D = nullptr;
    PFNGLREADPIXELSPROC ReadPixels = nullptr;
    PFNGLPIXELSTOREIPROC PixelStorei = nullptr;
    bool loaded = false;
};
Gl g_gl;

template <class F>
void load(F& f, PFNEGLGETPROCADDRESSPROC get, const char* name) {
    f = reinterpret_cast<F>(get(name));
}

bool load_gl(PFNEGLGETPROCADDRESSPROC get) {
    load(g_gl.GenTextures, get, "glGenTextures");
    load(g_gl.DeleteTextures, get, "glDeleteTextures");
    load(g_gl.BindTexture, get, "glBindTexture");
    load(g_gl.TexImage2D, get, "glTexImage2D");
    load(g_gl.GetIntegerv, get, "glGetIntegerv");
    load(g_gl.GenFramebuffers, get, "glGenFramebuffers");
    load(g_gl.DeleteFramebuffers, get, "glDeleteFramebuffers");
    load(g_gl.BindFramebuffer, get, "glBindFramebuffer");
    load(g_gl.FramebufferTexture2D, get, "glFramebufferTexture2D");
    load(g_gl.ReadPixels, get, "glReadPixels");
    load(g_gl.PixelStorei, get, "glPixelStorei");
    g_gl.loaded = g_gl.GenTextures && g_gl.DeleteTextures && g_gl.BindTexture && g_gl.TexImage2D && g_gl.GetIntegerv &&
                  g_gl.GenFramebuffers && g_gl.DeleteFramebuffers && g_gl.BindFramebuffer &&
                  g_gl.FramebufferTexture2D && g_gl.ReadPixels && g_gl.PixelStorei;
    return g_gl.loaded;
}

constexpr std::int64_t kFormats[] = {GL_SRGB8_ALPHA8, GL_RGBA8, GL_DEPTH_COMPONENT24};
constexpr std::uint32_t kImagesPerSwapchain = 3;

struct Swapchain {
    bool live = false;
    std::int64_t format = 0;
    std::uint32_t width = 0, height = 0;
    std::vector<GLuint> textures;
    std::uint32_t next = 0;  // the image the next acquire gives
    std::deque<std::uint32_t> acquired;  // in acquire order; the first is the one to wait on
    bool waited = false;  // the first acquired image was waited on
    int released = -1;  // the last released image, what xrEndFrame shows
};
std::deque<Swapchain> g_swapchains;  // addresses stay put

Swapchain* swapchain_of(XrSwapchain s) {
    for (Swapchain& c : g_swapchains)
        if (reinterpret_cast<XrSwapchain>(&c) == s && c.live) return &c;
    return nullptr;
}

XRAPI_ATTR XrResult XRAPI_CALL EnumerateSwapchainFormats(XrSession s, std::uint32_t capacity, std::uint32_t* count,
                                                         std::int64_t* formats) {
    if (XrResult r = session_check(s); XR_FAILED(r)) return r;
    return two_call(capacity, count, formats, std::size(kFormats),
                    [](std::int64_t& f, std::size_t i) { f = kFormats[i]; });
}

XRAPI_ATTR XrResult XRAPI_CALL CreateSwapchain(XrSession s, const XrSwapchainCreateInfo* info, XrSwapchain* out) {
    if (XrResult r = session_check(s); XR_FAILED(r)) return r;
    if (!info || !out || info->type != XR_TYPE_SWAPCHAIN_CREATE_INFO) return XR_ERROR_VALIDATION_FAILURE;
    if (std::find(std::begin(kFormats), std::end(kFormats), info->format) == std::end(kFormats))
        return XR_ERROR_SWAPCHAIN_FORMAT_UNSUPPORTED;
    if (info->width == 0 || info->height == 0 || info->width > config().max_swapchain_width ||
        info->height > config().max_swapchain_height || info->faceCount != 1 || info->arraySize != 1 ||
        info->mipCount != 1 || info->sampleCount != 1)
        return XR_ERROR_VALIDATION_FAILURE;
    if (!g_gl.loaded) return XR_ERROR_GRAPHICS_DEVICE_INVALID;
    Swapchain c;
    c.live = true;
    c.format = info->format;
    c.width = info->width;
    c.height = info->height;
    c.textures.resize(kImagesPerSwapchain);
    GLint bound = 0;
    g_gl.GetIntegerv(GL_TEXTURE_BINDING_2D, &bound);
    g_gl.GenTextures(kImagesPerSwapchain, c.textures.data());
    const bool depth = info->format == GL_DEPTH_COMPONENT24;
    for (GLuint t : c.textures) {
        g_gl.BindTexture(GL_TEXTURE_2D, t);
        g_gl.TexImage2D(GL_TEXTURE_2D, 0, static_cast<GLint>(info->format), static_cast<GLsizei>(info->width),
                        static_cast<GLsizei>(info->height), 0, depth ? GL_DEPTH_COMPONENT : GL_RGBA,
                        depth ? GL_UNSIGNED_INT : GL_UNSIGNED_BYTE, nullptr);
    }
    g_gl.BindTexture(GL_TEXTURE_2D, static_cast<GLuint>(bound));
    g_swapchains.push_back(std::move(c));
    *out = reinterpret_cast<XrSwapchain>(&g_swapchains.back());
    return XR_SUCCESS;
}

XRAPI_ATTR XrResult XRAPI_CALL DestroySwapchain(XrSwapchain s) {
    Swapchain* c = swapchain_of(s);
    if (!c) return XR_ERROR_HANDLE_INVALID;
    if (g_gl.loaded) g_gl.DeleteTextures(static_cast<GLsizei>(c->textures.size()), c->textures.data());
    c->live = false;
    return XR_SUCCESS;
}

XRAPI_ATTR XrResult XRAPI_CALL EnumerateSwapchainImages(XrSwapchain s, std::uint32_t capacity, std::uint32_t* count,
                                                        XrSwapchainImageBaseHeader* images) {
    Swapchain* c = swapchain_of(s);
    if (!c) return XR_ERROR_HANDLE_INVALID;
    auto* gl = reinterpret_cast<XrSwapchainImageOpenGLKHR*>(images);
    if (capacity && gl)
        for (std::uint32_t i = 0; i < capacity && i < c->textures.size(); ++i)
            if (gl[i].type != XR_TYPE_SWAPCHAIN_IMAGE_OPENGL_KHR) return XR_ERROR_VALIDATION_FAILURE;
    return two_call(capacity, count, gl, c->textures.size(),
                    [&](XrSwapchainImageOpenGLKHR& img, std::size_t i) { img.image = c->textures[i]; });
}

// The specification's order per image: acquire, wait, release; at most all images acquired.
XRAPI_ATTR XrResult XRAPI_CALL AcquireSwapchainImage(XrSwapchain s, const XrSwapchainImageAcquireInfo* info,
                                                     std::uint32_t* index) {
    Swapchain* c = swapchain_of(s);
    if (!c) return XR_ERROR_HANDLE_INVALID;
    if ((info && info->type != XR_TYPE_SWAPCHAIN_IMAGE_ACQUIRE_INFO) || !index) return XR_ERROR_VALIDATION_FAILURE;
    if (c->acquired.size() == c->textures.size()) return XR_ERROR_CALL_ORDER_INVALID;
    *index = c->next;
    c->acquired.push_back(c->next);
    c->next = (c->next + 1) % c->textures.size();
    return XR_SUCCESS;
}

XRAPI_ATTR XrResult XRAPI_CALL WaitSwapchainImage(XrSwapchain s, const XrSwapchainImageWaitInfo* info) {
    Swapchain* c = swapchain_of(s);
    if (!c) return XR_ERROR_HANDLE_INVALID;
    if (!info || info->type != XR_TYPE_SWAPCHAIN_IMAGE_WAIT_INFO) return XR_ERROR_VALIDATION_FAILURE;
    if (c->acquired.empty() || c->waited) return XR_ERROR_CALL_ORDER_INVALID;
    c->waited = true;
    return XR_SUCCESS;
}

XRAPI_ATTR XrResult XRAPI_CALL ReleaseSwapchainImage(XrSwapchain s, const XrSwapchainImageReleaseInfo* info) {
    Swapchain* c = swapchain_of(s);
    if (!c) return XR_ERROR_HANDLE_INVALID;
    if (info && info->type != XR_TYPE_SWAPCHAIN_IMAGE_RELEASE_INFO) return XR_ERROR_VALIDATION_FAILURE;
    if (c->acquired.empty() || !c->waited) return XR_ERROR_CALL_ORDER_INVALID;
    c->released = static_cast<int>(c->acquired.front());
    c->acquired.pop_front();
    c->waited = false;
    return XR_SUCCESS;
}

void reset_swapchains() { g_swapchains.clear(); }

// What xrEndFrame shows of a projection layer: each view's released image read back into
// `<dump_dir>/frame_<n>_view_<v>.rgba`: a line "W H\n", then W x H RGBA bytes, top row first
// (OpenGL's rows are bottom first).
void dump(const XrCompositionLayerProjection& layer, int frame) {
    const char* dir = std::getenv("VERGENCE_XR_TEST_DUMP");
    if (!dir || !*dir || !g_gl.loaded) return;
    GLint read_fbo = 0;
    g_gl.GetIntegerv(GL_READ_FRAMEBUFFER_BINDING, &read_fbo);
    GLuint fbo = 0;
    g_gl.GenFramebuffers(1, &fbo);
    g_gl.BindFramebuffer(GL_READ_FRAMEBUFFER, fbo);
    for (std::uint32_t v = 0; v < layer.viewCount; ++v) {
        const XrSwapchainSubImage& sub = layer.views[v].subImage;
        const Swapchain* c = swapchain_of(sub.swapchain);
        const auto w = sub.imageRect.extent.width, h = sub.imageRect.extent.height;
        g_gl.FramebufferTexture2D(GL_READ_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D,
                                  c->textures[static_cast<std::size_t>(c->released)], 0);
        std::vector<unsigned char> pixels(static_cast<std::size_t>(w) * h * 4);
        g_gl.PixelStorei(GL_PACK_ALIGNMENT, 1);
        g_gl.ReadPixels(sub.imageRect.offset.x, sub.imageRect.offset.y, w, h, GL_RGBA, GL_UNSIGNED_BYTE, pixels.data());
        std::ofstream out(std::string(dir) + "/frame_" + std::to_string(frame) + "_view_" + std::to_string(v) + ".rgba",
                          std::ios::binary);
        out << w << " " << h << "\n";
        for (int row = h - 1; row >= 0; --row)
            out.write(reinterpret_cast<const char*>(&pixels[static_cast<std::size_t>(row) * w * 4]), w * 4);
    }
    g_gl.BindFramebuffer(GL_READ_FRAMEBUFFER, static_cast<GLuint>(read_fbo));
    g_gl.DeleteFramebuffers(1, &fbo);
}

// A projection layer as the specification's xrEndFrame checks it: its views, each a released
// image of a live colour swapchain, inside the image.
XrResult check_layer(const XrCompositionLayerBaseHeader* base) {
    if (!base || base->type != XR_TYPE_COMPOSITION_LAYER_PROJECTION) return XR_ERROR_LAYER_INVALID;
    const auto& layer = *reinterpret_cast<const XrCompositionLayerProjection*>(base);
    if (!valid(layer.space)) return XR_ERROR_HANDLE_INVALID;
    if (layer.viewCount != config().views.size() || !layer.views) return XR_ERROR_VALIDATION_FAILURE;
    for (std::uint32_t v = 0; v < layer.viewCount; ++v) {
        const XrCompositionLayerProjectionView& view = layer.views[v];
        if (view.type != XR_TYPE_COMPOSITION_LAYER_PROJECTION_VIEW) return XR_ERROR_VALIDATION_FAILURE;
        const Swapchain* c = swapchain_of(view.subImage.swapchain);
        if (!c) return XR_ERROR_HANDLE_INVALID;
        if (c->released < 0) return XR_ERROR_CALL_ORDER_INVALID;
        const XrRect2Di& r = view.subImage.imageRect;
        if (r.offset.x < 0 || r.offset.y < 0 || r.extent.width <= 0 || r.extent.height <= 0 ||
            static_cast<std::uint32_t>(r.offset.x + r.extent.width) > c->width ||
            static_cast<std::uint32_t>(r.offset.y + r.extent.height) > c->height)
            return XR_ERROR_SWAPCHAIN_RECT_INVALID;
    }
    return XR_SUCCESS;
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
    if (n == "xrPollEvent") return give(&PollEvent);
    if (n == "xrCreateSession") return give(&CreateSession);
    if (n == "xrDestroySession") return give(&DestroySession);
    if (n == "xrBeginSession") return give(&BeginSession);
    if (n == "xrEndSession") return give(&EndSession);
    if (n == "xrRequestExitSession") return give(&RequestExitSession);
    if (n == "xrWaitFrame") return give(&WaitFrame);
    if (n == "xrBeginFrame") return give(&BeginFrame);
    if (n == "xrEndFrame") return give(&EndFrame);
    if (n == "xrEnumerateReferenceSpaces") return give(&EnumerateReferenceSpaces);
    if (n == "xrCreateReferenceSpace") return give(&CreateReferenceSpace);
    if (n == "xrDestroySpace") return give(&DestroySpace);
    if (n == "xrLocateViews") return give(&LocateViews);
    if (n == "xrLocateSpace") return give(&LocateSpace);
    if (n == "xrEnumerateSwapchainFormats") return give(&EnumerateSwapchainFormats);
    if (n == "xrCreateSwapchain") return give(&CreateSwapchain);
    if (n == "xrDestroySwapchain") return give(&DestroySwapchain);
    if (n == "xrEnumerateSwapchainImages") return give(&EnumerateSwapchainImages);
    if (n == "xrAcquireSwapchainImage") return give(&AcquireSwapchainImage);
    if (n == "xrWaitSwapchainImage") return give(&WaitSwapchainImage);
    if (n == "xrReleaseSwapchainImage") return give(&ReleaseSwapchainImage);
    // Extension functions: only with their extension enabled (specification, xrGetInstanceProcAddr).
    if (n == "xrGetOpenGLGraphicsRequirementsKHR" && enabled("XR_KHR_opengl_enable"))
        return give(&GetOpenGLGraphicsRequirements);
    if (n == "xrConvertTimespecTimeToTimeKHR" && enabled("XR_KHR_convert_timespec_time"))
        return give(&ConvertTimespecTimeToTime);
    if (n == "xrConvertTimeToTimespecTimeKHR" && enabled("XR_KHR_convert_timespec_time"))
        return give(&ConvertTimeToTimespecTime);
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
