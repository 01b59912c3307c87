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
//    "exit_after_frames": -1, "loss_after_frames": -1,
//    "stage_offset": {"position": [x, y, z], "orientation": [x, y, z, w]} (STAGE's origin in LOCAL;
//                    identity by default),
//    "head_motion": {"velocity_m_s": [vx, vy, vz], "yaw_rate_rad_s": r} (none by default),
//    "interaction_profile": "/interaction_profiles/khr/simple_controller" (what the controllers are),
//    "hands": {"left": {"grip": {"position": [x, y, z], "orientation": [x, y, z, w]},
//                       "aim": {...} (the grip by default), "velocity_m_s": [vx, vy, vz]},
//              "right": {...}} (in LOCAL; grips at (-0.2, -0.3, -0.4) and (0.2, -0.3, -0.4)),
//    "inputs": [{"path": "/user/hand/right/input/trigger/value", "value": 0.8,
//                "from_frame": 10, "to_frame": 40},
//               {"path": "/user/hand/left/input/thumbstick", "x": 0.5, "y": -0.5, ...}, ...],
//    "haptics_log": "file"}
//
// Motion is a pure function of XrTime, so runs repeat: at time t the head is "head" moved by
// head_motion's velocity * (t - t0) and then yawed about LOCAL +y by yaw_rate * (t - t0), and
// each hand's grip and aim are moved by its velocity * (t - t0); t0 is the first frame's
// predicted display time. Frame n is the one whose xrWaitFrame was the n-th call (from 0); an
// xrSyncActions after it sees the inputs whose [from_frame, to_frame) holds n (to_frame open by
// default); anything not listed reads 0 or false. A listed value is a number or a boolean; a
// 2D parent (thumbstick, trackpad) takes "x" and "y". Each xrApplyHapticFeedback appends
// {"frame", "subaction", "binding", "duration_ns", "frequency", "amplitude"} to haptics_log as a
// line of JSON, each xrStopHapticFeedback {"frame", "subaction", "stop": true}, one line per
// bound output. An input path the profile lacks, an unknown profile or a value of the wrong
// type in the keys from stage_offset on fails xrCreateInstance with XR_ERROR_RUNTIME_FAILURE
// and says why on stderr.
//
// What it implements so far: negotiation, instance creation and properties, the system and its
// view configuration, blend modes; XR_KHR_opengl_enable's graphics requirements and a session
// on an EGL (XR_MNDX_egl_enable) or Xlib binding, its state machine and events, reference
// spaces, views, frame timing (virtual: xrWaitFrame does not block; each frame's predicted
// display time is the previous one's plus the period, XrTime being CLOCK_MONOTONIC plus an
// offset), XR_KHR_convert_timespec_time, swapchains of GL textures made in the application's
// context (through the EGL binding's getProcAddress), and frames with a projection layer,
// whose views' images it reads back into files when VERGENCE_XR_TEST_DUMP names a folder; and
// the input system of the specification's chapter 11 (paths, action sets and actions, suggested
// bindings for the core profiles of 6.4, attachment, xrSyncActions and the action states with
// action-set priority, pose action spaces, haptics). Any other function is XR_ERROR_FUNCTION_UNSUPPORTED.
//
// Input, where the specification leaves the choice to the runtime: the configured profile is
// chosen, and XR_TYPE_EVENT_DATA_INTERACTION_PROFILE_CHANGED queued, by the first xrSyncActions
// after xrAttachSessionActionSets in a running session (11.4: "Interaction profile selection
// changes must only happen when xrSyncActions is called"; Monado's oxr_input.c queues it from
// xrSyncActions too, older Monado at attach), and only if the application suggested bindings
// for that profile. A scalar read as a boolean turns on above 0.7 and off below 0.3 (11.4 asks
// for a threshold and "should" hysteresis). A state's lastChangeTime is the predicted display
// time of the frame whose sync saw it change or become active. A pose action's source is its
// first suggested binding among the hands asked for. A binding on a hand the action's subaction
// paths leave out is not used.
#include <dlfcn.h>
#include <time.h>

#include <algorithm>
#include <array>
#include <climits>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <deque>
#include <fstream>
#include <map>
#include <optional>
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

// The core interaction profiles a hand-held controller can be (specification 6.4, "Interaction
// Profile Paths"), each with its component subpaths: those on both hands, then those on one.
struct Profile {
    const char* path;
    std::vector<std::string> both, left_only, right_only;
};

const std::vector<Profile>& profiles() {
    static const std::vector<Profile> kProfiles = {
        {"/interaction_profiles/khr/simple_controller",
         {"/input/select/click", "/input/menu/click", "/input/grip/pose", "/input/aim/pose", "/output/haptic"},
         {},
         {}},
        {"/interaction_profiles/htc/vive_controller",
         {"/input/system/click", "/input/squeeze/click", "/input/menu/click", "/input/trigger/click",
          "/input/trigger/value", "/input/trackpad/x", "/input/trackpad/y", "/input/trackpad/click",
          "/input/trackpad/touch", "/input/grip/pose", "/input/aim/pose", "/output/haptic"},
         {},
         {}},
        {"/interaction_profiles/microsoft/motion_controller",
         {"/input/menu/click", "/input/squeeze/click", "/input/trigger/value", "/input/thumbstick/x",
          "/input/thumbstick/y", "/input/thumbstick/click", "/input/trackpad/x", "/input/trackpad/y",
          "/input/trackpad/click", "/input/trackpad/touch", "/input/grip/pose", "/input/aim/pose", "/output/haptic"},
         {},
         {}},
        {"/interaction_profiles/oculus/touch_controller",
         {"/input/squeeze/value", "/input/trigger/value", "/input/trigger/touch", "/input/thumbstick/x",
          "/input/thumbstick/y", "/input/thumbstick/click", "/input/thumbstick/touch", "/input/thumbrest/touch",
          "/input/grip/pose", "/input/aim/pose", "/output/haptic"},
         {"/input/x/click", "/input/x/touch", "/input/y/click", "/input/y/touch", "/input/menu/click"},
         {"/input/a/click", "/input/a/touch", "/input/b/click", "/input/b/touch", "/input/system/click"}},
        {"/interaction_profiles/valve/index_controller",
         {"/input/system/click",  "/input/system/touch",     "/input/a/click",          "/input/a/touch",
          "/input/b/click",       "/input/b/touch",          "/input/squeeze/value",    "/input/squeeze/force",
          "/input/trigger/click", "/input/trigger/value",    "/input/trigger/touch",    "/input/thumbstick/x",
          "/input/thumbstick/y",  "/input/thumbstick/click", "/input/thumbstick/touch", "/input/trackpad/x",
          "/input/trackpad/y",    "/input/trackpad/force",   "/input/trackpad/touch",   "/input/grip/pose",
          "/input/aim/pose",      "/output/haptic"},
         {},
         {}},
    };
    return kProfiles;
}

const Profile* find_profile(const std::string& path) {
    for (const Profile& p : profiles())
        if (path == p.path) return &p;
    return nullptr;
}

// hand: 0 left, 1 right.
bool has_component(const Profile& p, int hand, const std::string& sub) {
    auto in = [&](const std::vector<std::string>& list) {
        return std::find(list.begin(), list.end(), sub) != list.end();
    };
    return in(p.both) || in(hand == 0 ? p.left_only : p.right_only);
}

// A parent of components (".../input/trigger"), which a suggested binding may name (11.4).
bool has_parent(const Profile& p, int hand, const std::string& sub) {
    if (sub.rfind("/input/", 0) != 0) return false;
    for (const auto* list : {&p.both, hand == 0 ? &p.left_only : &p.right_only})
        for (const std::string& c : *list)
            if (c.rfind(sub + "/", 0) == 0) return true;
    return false;
}

constexpr const char* kHandPaths[2] = {"/user/hand/left", "/user/hand/right"};

// Which hand a path is under (0 left, 1 right, -1 neither), and the rest of it in `sub`.
int hand_of(const std::string& path, std::string& sub) {
    for (int h = 0; h < 2; ++h) {
        const std::string top = kHandPaths[h];
        if (path.rfind(top + "/", 0) == 0) {
            sub = path.substr(top.size());
            return h;
        }
    }
    return -1;
}

struct HandConfig {
    XrPosef grip{{0, 0, 0, 1}, {0, 0, 0}}, aim{{0, 0, 0, 1}, {0, 0, 0}};
    XrVector3f velocity_m_s{0, 0, 0};
};

// One entry of "inputs": a component's value, or a 2D parent's x and y, over [from, to) frames.
struct ScriptedInput {
    std::string path;
    float value = 0, x = 0, y = 0;
    bool two_d = false;
    int from_frame = 0, to_frame = INT_MAX;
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
    XrPosef stage_offset{{0, 0, 0, 1}, {0, 0, 0}};  // STAGE's origin in LOCAL
    XrVector3f head_velocity_m_s{0, 0, 0};
    double head_yaw_rate_rad_s = 0;
    std::string interaction_profile = "/interaction_profiles/khr/simple_controller";
    std::array<HandConfig, 2> hands{
        HandConfig{{{0, 0, 0, 1}, {-0.2f, -0.3f, -0.4f}}, {{0, 0, 0, 1}, {-0.2f, -0.3f, -0.4f}}},
        HandConfig{{{0, 0, 0, 1}, {0.2f, -0.3f, -0.4f}}, {{0, 0, 0, 1}, {0.2f, -0.3f, -0.4f}}}};
    std::vector<ScriptedInput> inputs;
    std::string haptics_log;
    std::string error;  // what is wrong with the file; xrCreateInstance fails with it
};

XrPosef pose_from(const nlohmann::json& j, XrPosef p) {
    if (j.contains("position")) {
        const auto v = j["position"].get<std::array<float, 3>>();
        p.position = {v[0], v[1], v[2]};
    }
    if (j.contains("orientation")) {
        const auto q = j["orientation"].get<std::array<float, 4>>();
        p.orientation = {q[0], q[1], q[2], q[3]};
    }
    return p;
}

XrVector3f vector_from(const nlohmann::json& j) {
    const auto v = j.get<std::array<float, 3>>();
    return {v[0], v[1], v[2]};
}

// The input part of the file: the profile, the hands, the scripted inputs; an empty string, or
// what is wrong.
std::string read_input_config(const nlohmann::json& j, Config& c) {
    c.interaction_profile = j.value("interaction_profile", c.interaction_profile);
    const Profile* profile = find_profile(c.interaction_profile);
    if (!profile)
        return "\"interaction_profile\": \"" + c.interaction_profile +
               "\" is not a core profile of a hand-held controller (OpenXR 1.0, 6.4)";
    if (j.contains("hands")) {
        for (int h = 0; h < 2; ++h) {
            const char* name = h == 0 ? "left" : "right";
            if (!j["hands"].contains(name)) continue;
            const auto& hand = j["hands"][name];
            HandConfig& out = c.hands[static_cast<std::size_t>(h)];
            if (hand.contains("grip")) out.aim = out.grip = pose_from(hand["grip"], out.grip);
            if (hand.contains("aim")) out.aim = pose_from(hand["aim"], out.aim);
            if (hand.contains("velocity_m_s")) out.velocity_m_s = vector_from(hand["velocity_m_s"]);
        }
    }
    if (j.contains("inputs")) {
        for (const auto& in : j["inputs"]) {
            ScriptedInput s;
            s.path = in.at("path").get<std::string>();
            s.two_d = in.contains("x") || in.contains("y");
            s.x = in.value("x", 0.0f);
            s.y = in.value("y", 0.0f);
            if (in.contains("value"))
                s.value = in["value"].is_boolean() ? (in["value"].get<bool>() ? 1.0f : 0.0f) : in["value"].get<float>();
            s.from_frame = in.value("from_frame", 0);
            s.to_frame = in.value("to_frame", INT_MAX);
            std::string sub;
            const int hand = hand_of(s.path, sub);
            const bool known =
                hand >= 0 &&
                (s.two_d ? has_component(*profile, hand, sub + "/x") && has_component(*profile, hand, sub + "/y")
                         : has_component(*profile, hand, sub) && sub.rfind("/input/", 0) == 0 &&
                               sub.find("/pose") == std::string::npos);
            if (!known)
                return "\"inputs\": \"" + s.path + "\" is not " + (s.two_d ? "a 2D input" : "a button or axis") +
                       " of " + c.interaction_profile + " (OpenXR 1.0, 6.4 lists them)";
            c.inputs.push_back(s);
        }
    }
    c.haptics_log = j.value("haptics_log", c.haptics_log);
    return {};
}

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
        try {
            if (j.contains("stage_offset")) c.stage_offset = pose_from(j["stage_offset"], c.stage_offset);
            if (j.contains("head_motion")) {
                const auto& m = j["head_motion"];
                if (m.contains("velocity_m_s")) c.head_velocity_m_s = vector_from(m["velocity_m_s"]);
                c.head_yaw_rate_rad_s = m.value("yaw_rate_rad_s", 0.0);
            }
            c.error = read_input_config(j, c);
        } catch (const nlohmann::json::exception& e) {
            c.error = e.what();
        }
        if (!c.error.empty()) c.error = std::string("VERGENCE_XR_TEST_CONFIG ") + path + ": " + c.error;
        return c;
    }();
    return loaded;
}

// How a bound input source reads into its action (specification 11.4, "Suggested Bindings").
enum class Read {
    kBool,  // a click or touch: 0 or 1
    kThreshold,  // a scalar read as a boolean: pressed above a threshold, with hysteresis
    kScalar,  // a value, force or axis
    kVector,  // a 2D parent's x and y
    kPose,
    kHaptic,
};

// An action bound, for this session, to one input source or output of the current profile.
struct Binding {
    int hand;  // 0 left, 1 right
    std::string sub;  // the source under the hand: "/input/trigger/value", "/input/thumbstick"
    Read read;
    bool pressed = false;  // kThreshold: the state the hysteresis holds
};

// An action's state for one set of hands, as of the last xrSyncActions.
struct ActionState {
    bool active = false, changed = false;
    float value = 0;  // a boolean's 0 or 1, or a float
    XrVector2f vector{0, 0};
    XrTime last_change = 0;
};

struct ActionSet {
    bool live = false;
    std::string name, localized;
    std::uint32_t priority = 0;
    bool attached = false;  // immutable from then on (11.4, xrAttachSessionActionSets)
};

struct Action {
    bool live = false;  // a destroyed action's state stays, for its spaces (11.3, xrDestroyAction)
    ActionSet* set = nullptr;
    std::string name, localized;
    XrActionType type = XR_ACTION_TYPE_BOOLEAN_INPUT;
    std::vector<XrPath> subactions;
    std::vector<Binding> bindings;  // for the session, from its first xrSyncActions
    std::array<ActionState, 4> states;  // by the hands asked for: 1 left, 2 right, 3 both; 0 none
    unsigned synced_hands = 0;  // the hands the last xrSyncActions made active
};

// One instance at a time (the 1.0.20 loader allows no more); its handle is this object's address.
struct Instance {
    bool live = false;
    std::vector<std::string> enabled;
    bool graphics_requirements_asked = false;  // xrGetOpenGLGraphicsRequirementsKHR, before a session
    std::deque<XrEventDataBuffer> events;  // in the order they happened
    std::vector<std::string> paths;  // XrPath n is paths[n - 1]
    std::deque<ActionSet> action_sets;  // addresses stay put: they are the handles
    std::deque<Action> actions;
    std::map<XrPath, std::vector<std::pair<Action*, XrPath>>> suggested;  // by profile: action, binding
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
    if (!config().error.empty()) {
        std::fprintf(stderr, "%s; fix the file or unset the variable\n", config().error.c_str());
        return XR_ERROR_RUNTIME_FAILURE;
    }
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
    XrTime first_predicted = 0;  // of the first: t0, where motion starts
    int frames_waited = 0;  // the frame an xrSyncActions sees is the last waited, frames_waited - 1
    int frames_ended = 0;
    std::vector<ActionSet*> attached;  // by xrAttachSessionActionSets
    bool profile_chosen = false;  // by the first xrSyncActions after it
    XrPath profile = XR_NULL_PATH;  // both hands'; XR_NULL_PATH while nothing is bound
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

// glXGetProcAddressARB of the GLX library already in the process (libglvnd's libGLX, or a
// libGL), which a GLX context's application has loaded. It takes a const GLubyte* where
// eglGetProcAddress takes a const char*, the same pointer at the ABI.
PFNEGLGETPROCADDRESSPROC glx_get_proc_address() {
    for (const char* lib : {"libGLX.so.0", "libGL.so.1"})
        if (void* h = dlopen(lib, RTLD_LAZY | RTLD_NOLOAD))
            if (void* f = dlsym(h, "glXGetProcAddressARB")) return reinterpret_cast<PFNEGLGETPROCADDRESSPROC>(f);
    return nullptr;
}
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
    // The EGL binding brings its getProcAddress; the Xlib binding's context is GLX, whose
    // functions come from the GLX library the application has loaded.
    if (egl && !load_gl(egl->getProcAddress)) return XR_ERROR_GRAPHICS_DEVICE_INVALID;
    if (!egl) {
        const auto get = glx_get_proc_address();
        if (!get || !load_gl(get)) return XR_ERROR_GRAPHICS_DEVICE_INVALID;
    }
    g_session = {};
    g_session.live = true;
    *out = session_handle();
    enter(XR_SESSION_STATE_IDLE);
    enter(XR_SESSION_STATE_READY);
    return XR_SUCCESS;
}

void unbind_actions();  // what a session's end takes from the actions (below)

XRAPI_ATTR XrResult XRAPI_CALL DestroySession(XrSession s) {
    if (!valid(s)) return XR_ERROR_HANDLE_INVALID;
    g_session = {};
    unbind_actions();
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
    if (g_session.frames_waited++ == 0) g_session.first_predicted = g_session.predicted;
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
// A reference space, or an action space (action set): a pose action's source on the hands asked for.
struct Space {
    XrReferenceSpaceType type = XR_REFERENCE_SPACE_TYPE_LOCAL;
    const Action* action = nullptr;
    unsigned hands = 3;  // of an action space: 1 left, 2 right, 3 either
    XrPosef offset{{0, 0, 0, 1}, {0, 0, 0}};  // poseInActionSpace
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

// Hamilton product: a after b.
XrQuaternionf multiply(const XrQuaternionf& a, const XrQuaternionf& b) {
    return {a.w * b.x + a.x * b.w + a.y * b.z - a.z * b.y, a.w * b.y - a.x * b.z + a.y * b.w + a.z * b.x,
            a.w * b.z + a.x * b.y - a.y * b.x + a.z * b.w, a.w * b.w - a.x * b.x - a.y * b.y - a.z * b.z};
}

// The pose b (given in a's frame) in the frame a is given in.
XrPosef compose(const XrPosef& a, const XrPosef& b) {
    const XrVector3f p = rotate(a.orientation, b.position);
    return {multiply(a.orientation, b.orientation), {a.position.x + p.x, a.position.y + p.y, a.position.z + p.z}};
}

XrPosef inverse(const XrPosef& a) {
    const XrQuaternionf q{-a.orientation.x, -a.orientation.y, -a.orientation.z, a.orientation.w};
    const XrVector3f p = rotate(q, a.position);
    return {q, {-p.x, -p.y, -p.z}};
}

// Seconds since t0 (the first frame's predicted display time); 0 before the first frame.
double since_start_s(XrTime t) {
    if (g_session.first_predicted == 0) return 0;
    return static_cast<double>(t - g_session.first_predicted) * 1e-9;
}

XrPosef moved(XrPosef p, const XrVector3f& velocity_m_s, double dt_s) {
    p.position.x += static_cast<float>(velocity_m_s.x * dt_s);
    p.position.y += static_cast<float>(velocity_m_s.y * dt_s);
    p.position.z += static_cast<float>(velocity_m_s.z * dt_s);
    return p;
}

// The head in LOCAL at t: the configured pose, moved, then yawed about LOCAL +y. Each eye is
// ipd/2 along the head's x axis from it, looking where the head looks.
XrPosef head_pose(XrTime t) {
    const Config& c = config();
    const double dt = since_start_s(t);
    XrPosef p{};
    p.orientation = {c.head_orientation[0], c.head_orientation[1], c.head_orientation[2], c.head_orientation[3]};
    p.position = {c.head_position[0], c.head_position[1], c.head_position[2]};
    p = moved(p, c.head_velocity_m_s, dt);
    const double half = 0.5 * c.head_yaw_rate_rad_s * dt;
    const XrQuaternionf yaw{0, static_cast<float>(std::sin(half)), 0, static_cast<float>(std::cos(half))};
    p.orientation = multiply(yaw, p.orientation);
    return p;
}

// An action space's pose source: its action's first pose binding on the hands the space asks
// for, among those the last xrSyncActions made active.
const Binding* pose_source(const Space& s) {
    for (const Binding& b : s.action->bindings)
        if (b.read == Read::kPose && (s.hands & s.action->synced_hands & (1u << b.hand))) return &b;
    return nullptr;
}

// Where a space is in LOCAL at t; nullopt while it cannot be located (an action space whose
// action is not active).
std::optional<XrPosef> in_local(const Space& s, XrTime t) {
    if (s.action) {
        const Binding* b = pose_source(s);
        if (!b) return std::nullopt;
        const HandConfig& hand = config().hands[static_cast<std::size_t>(b->hand)];
        const XrPosef source = b->sub == "/input/aim/pose" ? hand.aim : hand.grip;
        return compose(moved(source, hand.velocity_m_s, since_start_s(t)), s.offset);
    }
    if (s.type == XR_REFERENCE_SPACE_TYPE_VIEW) return head_pose(t);
    if (s.type == XR_REFERENCE_SPACE_TYPE_STAGE) return config().stage_offset;
    return XrPosef{{0, 0, 0, 1}, {0, 0, 0}};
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
    const std::optional<XrPosef> base = in_local(space_of(info->space), info->displayTime);
    state->viewStateFlags = base ? XR_VIEW_STATE_ORIENTATION_VALID_BIT | XR_VIEW_STATE_POSITION_VALID_BIT |
                                       XR_VIEW_STATE_ORIENTATION_TRACKED_BIT | XR_VIEW_STATE_POSITION_TRACKED_BIT
                                 : 0;
    const XrPosef head =
        base ? compose(inverse(*base), head_pose(info->displayTime)) : XrPosef{{0, 0, 0, 1}, {0, 0, 0}};
    return two_call(capacity, count, views, n, [&](XrView& v, std::size_t i) {
        const float side = n == 1 ? 0.0f : (i == 0 ? -0.5f : 0.5f);
        const XrVector3f offset = rotate(head.orientation, {side * c.ipd_m, 0, 0});
        v.pose.orientation = head.orientation;
        v.pose.position = {head.position.x + offset.x, head.position.y + offset.y, head.position.z + offset.z};
        const auto& f = c.fov[std::min(i, c.fov.size() - 1)];
        v.fov = {f[0], f[1], f[2], f[3]};
    });
}

// Any pair of spaces: both in LOCAL at t, then the one in the other's frame.
XRAPI_ATTR XrResult XRAPI_CALL LocateSpace(XrSpace space, XrSpace base, XrTime time, XrSpaceLocation* location) {
    if (!valid(space) || !valid(base)) return XR_ERROR_HANDLE_INVALID;
    if (!location || location->type != XR_TYPE_SPACE_LOCATION) return XR_ERROR_VALIDATION_FAILURE;
    if (time <= 0) return XR_ERROR_TIME_INVALID;
    const std::optional<XrPosef> s = in_local(space_of(space), time), b = in_local(space_of(base), time);
    if (!s || !b) {
        location->locationFlags = 0;
        location->pose = {{0, 0, 0, 1}, {0, 0, 0}};
        return XR_SUCCESS;
    }
    location->locationFlags = XR_SPACE_LOCATION_ORIENTATION_VALID_BIT | XR_SPACE_LOCATION_POSITION_VALID_BIT |
                              XR_SPACE_LOCATION_ORIENTATION_TRACKED_BIT | XR_SPACE_LOCATION_POSITION_TRACKED_BIT;
    location->pose = compose(inverse(*b), *s);
    return XR_SUCCESS;
}

// ---- input (specification chapter 11, paths of chapter 6) ----
// A well-formed path string (6.2): [a-z0-9-_./], starting with one slash, not ending with one,
// no empty level and no level only of periods.
bool well_formed(const std::string& s) {
    if (s.size() < 2 || s.size() >= XR_MAX_PATH_LENGTH || s[0] != '/' || s.back() == '/') return false;
    for (char ch : s)
        if (!((ch >= 'a' && ch <= 'z') || (ch >= '0' && ch <= '9') || ch == '-' || ch == '_' || ch == '.' || ch == '/'))
            return false;
    for (std::size_t start = 1; start <= s.size();) {
        const std::size_t end = std::min(s.find('/', start), s.size());
        if (end == start || s.find_first_not_of('.', start) >= end) return false;
        start = end + 1;
    }
    return true;
}

XrPath intern(const std::string& s) {
    auto& paths = g_instance.paths;
    const auto it = std::find(paths.begin(), paths.end(), s);
    if (it != paths.end()) return static_cast<XrPath>(it - paths.begin() + 1);
    paths.push_back(s);
    return static_cast<XrPath>(paths.size());
}

bool valid_path(XrPath p) { return p != XR_NULL_PATH && p <= g_instance.paths.size(); }
const std::string& path_string(XrPath p) { return g_instance.paths[static_cast<std::size_t>(p - 1)]; }

XRAPI_ATTR XrResult XRAPI_CALL StringToPath(XrInstance instance, const char* string, XrPath* path) {
    if (!valid(instance)) return XR_ERROR_HANDLE_INVALID;
    if (!string || !path) return XR_ERROR_VALIDATION_FAILURE;
    if (!well_formed(string)) return XR_ERROR_PATH_FORMAT_INVALID;
    *path = intern(string);
    return XR_SUCCESS;
}

XRAPI_ATTR XrResult XRAPI_CALL PathToString(XrInstance instance, XrPath path, std::uint32_t capacity,
                                            std::uint32_t* count, char* buffer) {
    if (!valid(instance)) return XR_ERROR_HANDLE_INVALID;
    if (!valid_path(path)) return XR_ERROR_PATH_INVALID;
    const std::string& s = path_string(path);
    return two_call(capacity, count, buffer, s.size() + 1, [&](char& c, std::size_t i) { c = s.c_str()[i]; });
}

// The hands a subaction path names: XR_NULL_PATH both; a top-level path other than a hand none.
unsigned hands_of(XrPath p) {
    if (p == XR_NULL_PATH) return 3;
    if (path_string(p) == kHandPaths[0]) return 1;
    if (path_string(p) == kHandPaths[1]) return 2;
    return 0;
}

// An action's or action set's name: non-empty (else XR_ERROR_NAME_INVALID) and one level of a
// well-formed path (else XR_ERROR_PATH_FORMAT_INVALID, as 11.2 and 11.3 say).
XrResult check_name(const char* name, std::size_t size) {
    const std::size_t n = strnlen(name, size);
    if (n == size) return XR_ERROR_VALIDATION_FAILURE;  // not terminated
    if (n == 0) return XR_ERROR_NAME_INVALID;
    const std::string level(name, n);
    if (level.find('/') != std::string::npos || !well_formed("/" + level)) return XR_ERROR_PATH_FORMAT_INVALID;
    return XR_SUCCESS;
}

XrResult check_localized(const char* name, std::size_t size) {
    const std::size_t n = strnlen(name, size);
    if (n == size) return XR_ERROR_VALIDATION_FAILURE;
    return n == 0 ? XR_ERROR_LOCALIZED_NAME_INVALID : XR_SUCCESS;
}

template <class T>
T* live_of(std::deque<T>& objects, const void* handle) {
    for (T& o : objects)
        if (&o == handle && o.live) return &o;
    return nullptr;
}
ActionSet* action_set_of(XrActionSet s) { return live_of(g_instance.action_sets, s); }
Action* action_of(XrAction a) { return live_of(g_instance.actions, a); }

bool attached(const ActionSet* set) {
    return std::find(g_session.attached.begin(), g_session.attached.end(), set) != g_session.attached.end();
}

XRAPI_ATTR XrResult XRAPI_CALL CreateActionSet(XrInstance instance, const XrActionSetCreateInfo* info,
                                               XrActionSet* out) {
    if (!valid(instance)) return XR_ERROR_HANDLE_INVALID;
    if (!info || !out || info->type != XR_TYPE_ACTION_SET_CREATE_INFO) return XR_ERROR_VALIDATION_FAILURE;
    if (XrResult r = check_name(info->actionSetName, sizeof info->actionSetName); XR_FAILED(r)) return r;
    if (XrResult r = check_localized(info->localizedActionSetName, sizeof info->localizedActionSetName); XR_FAILED(r))
        return r;
    for (const ActionSet& set : g_instance.action_sets) {
        if (!set.live) continue;
        if (set.name == info->actionSetName) return XR_ERROR_NAME_DUPLICATED;
        if (set.localized == info->localizedActionSetName) return XR_ERROR_LOCALIZED_NAME_DUPLICATED;
    }
    g_instance.action_sets.push_back({true, info->actionSetName, info->localizedActionSetName, info->priority, false});
    *out = reinterpret_cast<XrActionSet>(&g_instance.action_sets.back());
    return XR_SUCCESS;
}

// Its actions go with it (11.2).
XRAPI_ATTR XrResult XRAPI_CALL DestroyActionSet(XrActionSet s) {
    ActionSet* set = action_set_of(s);
    if (!set) return XR_ERROR_HANDLE_INVALID;
    set->live = false;
    for (Action& a : g_instance.actions)
        if (a.set == set) a.live = false;
    return XR_SUCCESS;
}

XRAPI_ATTR XrResult XRAPI_CALL CreateAction(XrActionSet s, const XrActionCreateInfo* info, XrAction* out) {
    ActionSet* set = action_set_of(s);
    if (!set) return XR_ERROR_HANDLE_INVALID;
    if (!info || !out || info->type != XR_TYPE_ACTION_CREATE_INFO) return XR_ERROR_VALIDATION_FAILURE;
    if (set->attached) return XR_ERROR_ACTIONSETS_ALREADY_ATTACHED;
    switch (info->actionType) {
        case XR_ACTION_TYPE_BOOLEAN_INPUT:
        case XR_ACTION_TYPE_FLOAT_INPUT:
        case XR_ACTION_TYPE_VECTOR2F_INPUT:
        case XR_ACTION_TYPE_POSE_INPUT:
        case XR_ACTION_TYPE_VIBRATION_OUTPUT: break;
        default: return XR_ERROR_VALIDATION_FAILURE;
    }
    if (XrResult r = check_name(info->actionName, sizeof info->actionName); XR_FAILED(r)) return r;
    if (XrResult r = check_localized(info->localizedActionName, sizeof info->localizedActionName); XR_FAILED(r))
        return r;
    if (info->countSubactionPaths && !info->subactionPaths) return XR_ERROR_VALIDATION_FAILURE;
    std::vector<XrPath> subactions;
    for (std::uint32_t i = 0; i < info->countSubactionPaths; ++i) {
        const XrPath p = info->subactionPaths[i];
        if (!valid_path(p)) return XR_ERROR_PATH_INVALID;
        const std::string& top = path_string(p);
        const bool allowed =
            top == "/user/head" || top == kHandPaths[0] || top == kHandPaths[1] || top == "/user/gamepad";
        if (!allowed || std::find(subactions.begin(), subactions.end(), p) != subactions.end())
            return XR_ERROR_PATH_UNSUPPORTED;
        subactions.push_back(p);
    }
    for (const Action& a : g_instance.actions) {
        if (!a.live || a.set != set) continue;
        if (a.name == info->actionName) return XR_ERROR_NAME_DUPLICATED;
        if (a.localized == info->localizedActionName) return XR_ERROR_LOCALIZED_NAME_DUPLICATED;
    }
    Action a;
    a.live = true;
    a.set = set;
    a.name = info->actionName;
    a.localized = info->localizedActionName;
    a.type = info->actionType;
    a.subactions = std::move(subactions);
    g_instance.actions.push_back(std::move(a));
    *out = reinterpret_cast<XrAction>(&g_instance.actions.back());
    return XR_SUCCESS;
}

XRAPI_ATTR XrResult XRAPI_CALL DestroyAction(XrAction action) {
    Action* a = action_of(action);
    if (!a) return XR_ERROR_HANDLE_INVALID;
    a->live = false;
    return XR_SUCCESS;
}

// Every binding must be a path the profile lists, or a parent of some (11.4,
// xrSuggestInteractionProfileBindings); a later call for the same profile replaces the earlier.
XRAPI_ATTR XrResult XRAPI_CALL SuggestInteractionProfileBindings(XrInstance instance,
                                                                 const XrInteractionProfileSuggestedBinding* info) {
    if (!valid(instance)) return XR_ERROR_HANDLE_INVALID;
    if (!info || info->type != XR_TYPE_INTERACTION_PROFILE_SUGGESTED_BINDING || info->countSuggestedBindings == 0 ||
        !info->suggestedBindings)
        return XR_ERROR_VALIDATION_FAILURE;
    if (!valid_path(info->interactionProfile)) return XR_ERROR_PATH_INVALID;
    const Profile* profile = find_profile(path_string(info->interactionProfile));
    if (!profile) return XR_ERROR_PATH_UNSUPPORTED;
    std::vector<std::pair<Action*, XrPath>> bindings;
    for (std::uint32_t i = 0; i < info->countSuggestedBindings; ++i) {
        const XrActionSuggestedBinding& b = info->suggestedBindings[i];
        Action* a = action_of(b.action);
        if (!a) return XR_ERROR_HANDLE_INVALID;
        if (!valid_path(b.binding)) return XR_ERROR_PATH_INVALID;
        std::string sub;
        const int hand = hand_of(path_string(b.binding), sub);
        if (hand < 0 || !(has_component(*profile, hand, sub) || has_parent(*profile, hand, sub)))
            return XR_ERROR_PATH_UNSUPPORTED;
        if (a->set->attached) return XR_ERROR_ACTIONSETS_ALREADY_ATTACHED;
        bindings.emplace_back(a, b.binding);
    }
    g_instance.suggested[info->interactionProfile] = std::move(bindings);
    return XR_SUCCESS;
}

XRAPI_ATTR XrResult XRAPI_CALL AttachSessionActionSets(XrSession s, const XrSessionActionSetsAttachInfo* info) {
    if (XrResult r = session_check(s); XR_FAILED(r)) return r;
    if (!info || info->type != XR_TYPE_SESSION_ACTION_SETS_ATTACH_INFO || info->countActionSets == 0 ||
        !info->actionSets)
        return XR_ERROR_VALIDATION_FAILURE;
    if (!g_session.attached.empty()) return XR_ERROR_ACTIONSETS_ALREADY_ATTACHED;
    std::vector<ActionSet*> sets;
    for (std::uint32_t i = 0; i < info->countActionSets; ++i) {
        ActionSet* set = action_set_of(info->actionSets[i]);
        if (!set) return XR_ERROR_HANDLE_INVALID;
        sets.push_back(set);
    }
    for (ActionSet* set : sets) set->attached = true;
    g_session.attached = std::move(sets);
    return XR_SUCCESS;
}

// A suggested binding as the action reads it (11.4, "Suggested Bindings"): a boolean takes a
// click or touch directly, a scalar through the threshold, and a parent's click before its
// value; a float takes a scalar directly, a click as 0 or 1, and a parent's value before its
// click; a vector a parent with x and y; a pose a pose or a parent's pose; a vibration an
// output. Anything else leaves the action unbound there.
std::optional<Binding> resolve(XrActionType type, const Profile& p, int hand, const std::string& sub) {
    auto has = [&](const std::string& s) { return has_component(p, hand, s); };
    const std::string component = sub.substr(sub.rfind('/') + 1);
    const bool boolean = component == "click" || component == "touch";
    const bool scalar = component == "value" || component == "force" || component == "x" || component == "y";
    const bool input = sub.rfind("/input/", 0) == 0;
    switch (type) {
        case XR_ACTION_TYPE_BOOLEAN_INPUT:
            if (has(sub) && input) {
                if (boolean) return Binding{hand, sub, Read::kBool};
                if (scalar) return Binding{hand, sub, Read::kThreshold};
                return std::nullopt;
            }
            if (has(sub + "/click")) return Binding{hand, sub + "/click", Read::kBool};
            if (has(sub + "/value")) return Binding{hand, sub + "/value", Read::kThreshold};
            return std::nullopt;
        case XR_ACTION_TYPE_FLOAT_INPUT:
            if (has(sub) && input) {
                if (boolean) return Binding{hand, sub, Read::kBool};
                if (scalar) return Binding{hand, sub, Read::kScalar};
                return std::nullopt;
            }
            if (has(sub + "/value")) return Binding{hand, sub + "/value", Read::kScalar};
            if (has(sub + "/click")) return Binding{hand, sub + "/click", Read::kBool};
            return std::nullopt;
        case XR_ACTION_TYPE_VECTOR2F_INPUT:
            if (has(sub + "/x") && has(sub + "/y")) return Binding{hand, sub, Read::kVector};
            return std::nullopt;
        case XR_ACTION_TYPE_POSE_INPUT:
            if (has(sub) && component == "pose") return Binding{hand, sub, Read::kPose};
            if (has(sub + "/pose")) return Binding{hand, sub + "/pose", Read::kPose};
            return std::nullopt;
        case XR_ACTION_TYPE_VIBRATION_OUTPUT:
            if (has(sub) && sub.rfind("/output/", 0) == 0) return Binding{hand, sub, Read::kHaptic};
            return std::nullopt;
        default: return std::nullopt;
    }
}

// The configured profile's suggested bindings, for the attached actions, and the event that
// says so; nothing when the application suggested none for it.
void choose_profile() {
    g_session.profile_chosen = true;
    const auto it = g_instance.suggested.find(intern(config().interaction_profile));
    if (it == g_instance.suggested.end()) return;
    const Profile& profile = *find_profile(config().interaction_profile);
    for (const auto& [action, path] : it->second) {
        if (!attached(action->set)) continue;
        std::string sub;
        const int hand = hand_of(path_string(path), sub);
        const XrPath top = intern(kHandPaths[hand]);
        if (!action->subactions.empty() &&
            std::find(action->subactions.begin(), action->subactions.end(), top) == action->subactions.end())
            continue;
        if (auto b = resolve(action->type, profile, hand, sub)) action->bindings.push_back(*b);
    }
    g_session.profile = it->first;
    XrEventDataBuffer buffer{};
    auto* e = reinterpret_cast<XrEventDataInteractionProfileChanged*>(&buffer);
    e->type = XR_TYPE_EVENT_DATA_INTERACTION_PROFILE_CHANGED;
    e->session = session_handle();
    g_instance.events.push_back(buffer);
}

void unbind_actions() {
    for (Action& a : g_instance.actions) {
        a.bindings.clear();
        a.states = {};
        a.synced_hands = 0;
    }
}

XRAPI_ATTR XrResult XRAPI_CALL GetCurrentInteractionProfile(XrSession s, XrPath top, XrInteractionProfileState* state) {
    if (XrResult r = session_check(s); XR_FAILED(r)) return r;
    if (!state || state->type != XR_TYPE_INTERACTION_PROFILE_STATE) return XR_ERROR_VALIDATION_FAILURE;
    if (g_session.attached.empty()) return XR_ERROR_ACTIONSET_NOT_ATTACHED;
    if (!valid_path(top)) return XR_ERROR_PATH_INVALID;
    const std::string& t = path_string(top);
    if (t != kHandPaths[0] && t != kHandPaths[1] && t != "/user/head" && t != "/user/gamepad" && t != "/user/treadmill")
        return XR_ERROR_PATH_UNSUPPORTED;
    state->interactionProfile = hands_of(top) ? g_session.profile : XR_NULL_PATH;
    return XR_SUCCESS;
}

// What the scripted inputs give a source in frame n: the last entry that covers it, else 0.
float scripted(int hand, const std::string& sub, int frame) {
    const std::string path = kHandPaths[hand] + sub;
    float v = 0;
    for (const ScriptedInput& in : config().inputs) {
        if (frame < in.from_frame || frame >= in.to_frame) continue;
        if (!in.two_d && in.path == path) v = in.value;
        if (in.two_d && path == in.path + "/x") v = in.x;
        if (in.two_d && path == in.path + "/y") v = in.y;
    }
    return v;
}

constexpr float kPressAbove = 0.7f, kReleaseBelow = 0.3f;  // a scalar read as a boolean

// A binding's reading in frame n; a threshold's hysteresis moves on.
ActionState reading(Binding& b, int frame) {
    ActionState r;
    switch (b.read) {
        case Read::kBool: r.value = scripted(b.hand, b.sub, frame) != 0 ? 1.0f : 0.0f; break;
        case Read::kThreshold: {
            const float v = scripted(b.hand, b.sub, frame);
            b.pressed = b.pressed ? v >= kReleaseBelow : v > kPressAbove;
            r.value = b.pressed ? 1.0f : 0.0f;
            break;
        }
        case Read::kScalar: r.value = scripted(b.hand, b.sub, frame); break;
        case Read::kVector:
            r.vector = {scripted(b.hand, b.sub + "/x", frame), scripted(b.hand, b.sub + "/y", frame)};
            break;
        case Read::kPose:
        case Read::kHaptic: break;
    }
    return r;
}

// An action's new state from its sources' readings (11.4, "multiple inputs"): a boolean is
// their OR, a float the largest in magnitude, a vector the longest.
ActionState combine(const Action& a, const std::vector<ActionState>& readings, const ActionState& before, XrTime now) {
    ActionState next;
    next.active = !readings.empty();
    for (const ActionState& r : readings) {
        if (std::fabs(r.value) > std::fabs(next.value)) next.value = r.value;
        if (std::hypot(r.vector.x, r.vector.y) > std::hypot(next.vector.x, next.vector.y)) next.vector = r.vector;
    }
    if (!next.active || a.type == XR_ACTION_TYPE_POSE_INPUT || a.type == XR_ACTION_TYPE_VIBRATION_OUTPUT) {
        next.value = 0;
        next.vector = {0, 0};
        return next;
    }
    next.changed = next.value != before.value || next.vector.x != before.vector.x || next.vector.y != before.vector.y;
    next.last_change = next.changed || !before.active ? now : before.last_change;
    return next;
}

// The input source a binding reads: its identifier, without the component ("/input/trigger").
std::string source_of(const std::string& sub) { return sub.substr(0, sub.find('/', std::strlen("/input/"))); }

// Whether an action in an active set of higher priority reads the same input source on the same
// hand, which hides this binding (11.2, XrActionSetCreateInfo's priority).
bool outranked(const Action& a, const Binding& b) {
    if (b.sub.rfind("/input/", 0) != 0) return false;
    for (const Action& other : g_instance.actions) {
        if (other.set->priority <= a.set->priority || !(other.synced_hands & (1u << b.hand))) continue;
        for (const Binding& o : other.bindings)
            if (o.hand == b.hand && source_of(o.sub) == source_of(b.sub)) return true;
    }
    return false;
}

// The inputs of the last waited frame, into every attached action: active on the hands the
// active action sets name, when the session is focused, unless a set of higher priority reads
// the same source; inactive otherwise (11.5).
XRAPI_ATTR XrResult XRAPI_CALL SyncActions(XrSession s, const XrActionsSyncInfo* info) {
    if (XrResult r = session_check(s); XR_FAILED(r)) return r;
    if (!info || info->type != XR_TYPE_ACTIONS_SYNC_INFO || (info->countActiveActionSets && !info->activeActionSets))
        return XR_ERROR_VALIDATION_FAILURE;
    for (std::uint32_t i = 0; i < info->countActiveActionSets; ++i) {
        const XrActiveActionSet& active = info->activeActionSets[i];
        const ActionSet* set = action_set_of(active.actionSet);
        if (!set) return XR_ERROR_HANDLE_INVALID;
        if (!attached(set)) return XR_ERROR_ACTIONSET_NOT_ATTACHED;
        if (active.subactionPath == XR_NULL_PATH) continue;
        if (!valid_path(active.subactionPath)) return XR_ERROR_PATH_INVALID;
        bool used = false;
        for (const Action& a : g_instance.actions)
            used = used || (a.set == set && std::find(a.subactions.begin(), a.subactions.end(), active.subactionPath) !=
                                                a.subactions.end());
        if (!used) return XR_ERROR_PATH_UNSUPPORTED;
    }
    if (!g_session.attached.empty() && !g_session.profile_chosen && g_session.running) choose_profile();
    const bool focused = g_session.state == XR_SESSION_STATE_FOCUSED;
    const int frame = g_session.frames_waited - 1;
    const XrTime now = frame >= 0 ? g_session.predicted : monotonic_now();
    for (Action& a : g_instance.actions) {
        a.synced_hands = 0;
        for (std::uint32_t i = 0; focused && attached(a.set) && i < info->countActiveActionSets; ++i)
            if (action_set_of(info->activeActionSets[i].actionSet) == a.set)
                a.synced_hands |= hands_of(info->activeActionSets[i].subactionPath);
    }
    for (Action& a : g_instance.actions) {
        if (!attached(a.set)) continue;
        std::vector<ActionState> readings;
        for (Binding& b : a.bindings) readings.push_back(reading(b, frame));
        for (unsigned hands = 1; hands < 4; ++hands) {
            std::vector<ActionState> seen;
            for (std::size_t i = 0; i < a.bindings.size(); ++i)
                if (hands & a.synced_hands & (1u << a.bindings[i].hand) && !outranked(a, a.bindings[i]))
                    seen.push_back(readings[i]);
            a.states[hands] = combine(a, seen, a.states[hands], now);
        }
    }
    return focused ? XR_SUCCESS : XR_SESSION_NOT_FOCUSED;
}

// The hands a query's subaction path asks for: XR_NULL_PATH all the action's; else one the
// action was made with (11.3).
XrResult subaction_hands(const Action& a, XrPath subaction, unsigned& hands) {
    if (subaction == XR_NULL_PATH) {
        hands = 3;
        return XR_SUCCESS;
    }
    if (!valid_path(subaction)) return XR_ERROR_PATH_INVALID;
    if (std::find(a.subactions.begin(), a.subactions.end(), subaction) == a.subactions.end())
        return XR_ERROR_PATH_UNSUPPORTED;
    hands = hands_of(subaction);
    return XR_SUCCESS;
}

// The checks every xrGetActionState* starts with, and the state it asks for.
XrResult action_state(XrSession s, const XrActionStateGetInfo* info, XrActionType type, const ActionState*& out) {
    if (XrResult r = session_check(s); XR_FAILED(r)) return r;
    if (!info || info->type != XR_TYPE_ACTION_STATE_GET_INFO) return XR_ERROR_VALIDATION_FAILURE;
    const Action* a = action_of(info->action);
    if (!a) return XR_ERROR_HANDLE_INVALID;
    if (a->type != type) return XR_ERROR_ACTION_TYPE_MISMATCH;
    if (!attached(a->set)) return XR_ERROR_ACTIONSET_NOT_ATTACHED;
    unsigned hands = 0;
    if (XrResult r = subaction_hands(*a, info->subactionPath, hands); XR_FAILED(r)) return r;
    out = &a->states[hands];
    return XR_SUCCESS;
}

// What xrGetActionStateBoolean, Float and Vector2f share; `current` gives the state's value.
template <class State, class Current>
XrResult fill_state(XrSession s, const XrActionStateGetInfo* info, State* state, XrStructureType state_type,
                    XrActionType type, Current current) {
    if (!state || state->type != state_type) return XR_ERROR_VALIDATION_FAILURE;
    const ActionState* a = nullptr;
    if (XrResult r = action_state(s, info, type, a); XR_FAILED(r)) return r;
    state->currentState = current(*a);
    state->changedSinceLastSync = a->changed ? XR_TRUE : XR_FALSE;
    state->lastChangeTime = a->last_change;
    state->isActive = a->active ? XR_TRUE : XR_FALSE;
    return XR_SUCCESS;
}

XRAPI_ATTR XrResult XRAPI_CALL GetActionStateBoolean(XrSession s, const XrActionStateGetInfo* info,
                                                     XrActionStateBoolean* state) {
    return fill_state(s, info, state, XR_TYPE_ACTION_STATE_BOOLEAN, XR_ACTION_TYPE_BOOLEAN_INPUT,
                      [](const ActionState& a) { return a.value != 0 ? XR_TRUE : XR_FALSE; });
}

XRAPI_ATTR XrResult XRAPI_CALL GetActionStateFloat(XrSession s, const XrActionStateGetInfo* info,
                                                   XrActionStateFloat* state) {
    return fill_state(s, info, state, XR_TYPE_ACTION_STATE_FLOAT, XR_ACTION_TYPE_FLOAT_INPUT,
                      [](const ActionState& a) { return a.value; });
}

XRAPI_ATTR XrResult XRAPI_CALL GetActionStateVector2f(XrSession s, const XrActionStateGetInfo* info,
                                                      XrActionStateVector2f* state) {
    return fill_state(s, info, state, XR_TYPE_ACTION_STATE_VECTOR2F, XR_ACTION_TYPE_VECTOR2F_INPUT,
                      [](const ActionState& a) { return a.vector; });
}

XRAPI_ATTR XrResult XRAPI_CALL GetActionStatePose(XrSession s, const XrActionStateGetInfo* info,
                                                  XrActionStatePose* state) {
    if (!state || state->type != XR_TYPE_ACTION_STATE_POSE) return XR_ERROR_VALIDATION_FAILURE;
    const ActionState* a = nullptr;
    if (XrResult r = action_state(s, info, XR_ACTION_TYPE_POSE_INPUT, a); XR_FAILED(r)) return r;
    state->isActive = a->active ? XR_TRUE : XR_FALSE;
    return XR_SUCCESS;
}

XRAPI_ATTR XrResult XRAPI_CALL CreateActionSpace(XrSession s, const XrActionSpaceCreateInfo* info, XrSpace* out) {
    if (XrResult r = session_check(s); XR_FAILED(r)) return r;
    if (!info || !out || info->type != XR_TYPE_ACTION_SPACE_CREATE_INFO) return XR_ERROR_VALIDATION_FAILURE;
    const Action* a = action_of(info->action);
    if (!a) return XR_ERROR_HANDLE_INVALID;
    if (a->type != XR_ACTION_TYPE_POSE_INPUT) return XR_ERROR_ACTION_TYPE_MISMATCH;
    unsigned hands = 0;
    if (XrResult r = subaction_hands(*a, info->subactionPath, hands); XR_FAILED(r)) return r;
    g_spaces.push_back({XR_REFERENCE_SPACE_TYPE_LOCAL, a, hands, info->poseInActionSpace});
    *out = reinterpret_cast<XrSpace>(&g_spaces.back());
    return XR_SUCCESS;
}

// The checks both haptic calls start with (11.6), and the action's outputs they reach.
XrResult haptic_outputs(XrSession s, const XrHapticActionInfo* info, std::vector<const Binding*>& out) {
    if (XrResult r = session_check(s); XR_FAILED(r)) return r;
    if (!info || info->type != XR_TYPE_HAPTIC_ACTION_INFO) return XR_ERROR_VALIDATION_FAILURE;
    const Action* a = action_of(info->action);
    if (!a) return XR_ERROR_HANDLE_INVALID;
    if (a->type != XR_ACTION_TYPE_VIBRATION_OUTPUT) return XR_ERROR_ACTION_TYPE_MISMATCH;
    if (!attached(a->set)) return XR_ERROR_ACTIONSET_NOT_ATTACHED;
    unsigned hands = 0;
    if (XrResult r = subaction_hands(*a, info->subactionPath, hands); XR_FAILED(r)) return r;
    for (const Binding& b : a->bindings)
        if (b.read == Read::kHaptic && (hands & (1u << b.hand))) out.push_back(&b);
    return XR_SUCCESS;
}

void log_haptic(const nlohmann::json& line) {
    if (!config().haptics_log.empty()) std::ofstream(config().haptics_log, std::ios::app) << line.dump() << "\n";
}

// Output takes effect at once, not at the next sync, and only in a focused session (11.6).
XRAPI_ATTR XrResult XRAPI_CALL ApplyHapticFeedback(XrSession s, const XrHapticActionInfo* info,
                                                   const XrHapticBaseHeader* feedback) {
    std::vector<const Binding*> outputs;
    if (XrResult r = haptic_outputs(s, info, outputs); XR_FAILED(r)) return r;
    if (!feedback || feedback->type != XR_TYPE_HAPTIC_VIBRATION) return XR_ERROR_VALIDATION_FAILURE;
    if (g_session.state != XR_SESSION_STATE_FOCUSED) return XR_SESSION_NOT_FOCUSED;
    const auto& v = *reinterpret_cast<const XrHapticVibration*>(feedback);
    for (const Binding* b : outputs)
        log_haptic({{"frame", g_session.frames_waited - 1},
                    {"subaction", kHandPaths[b->hand]},
                    {"binding", kHandPaths[b->hand] + b->sub},
                    {"duration_ns", v.duration},
                    {"frequency", v.frequency},
                    {"amplitude", v.amplitude}});
    return XR_SUCCESS;
}

XRAPI_ATTR XrResult XRAPI_CALL StopHapticFeedback(XrSession s, const XrHapticActionInfo* info) {
    std::vector<const Binding*> outputs;
    if (XrResult r = haptic_outputs(s, info, outputs); XR_FAILED(r)) return r;
    if (g_session.state != XR_SESSION_STATE_FOCUSED) return XR_SESSION_NOT_FOCUSED;
    for (const Binding* b : outputs)
        log_haptic({{"frame", g_session.frames_waited - 1}, {"subaction", kHandPaths[b->hand]}, {"stop", true}});
    return XR_SUCCESS;
}

// The sources an action reads, by full path (a vector's, its 2D parent).
XRAPI_ATTR XrResult XRAPI_CALL EnumerateBoundSourcesForAction(XrSession s,
                                                              const XrBoundSourcesForActionEnumerateInfo* info,
                                                              std::uint32_t capacity, std::uint32_t* count,
                                                              XrPath* sources) {
    if (XrResult r = session_check(s); XR_FAILED(r)) return r;
    if (!info || info->type != XR_TYPE_BOUND_SOURCES_FOR_ACTION_ENUMERATE_INFO) return XR_ERROR_VALIDATION_FAILURE;
    const Action* a = action_of(info->action);
    if (!a) return XR_ERROR_HANDLE_INVALID;
    if (!attached(a->set)) return XR_ERROR_ACTIONSET_NOT_ATTACHED;
    std::vector<XrPath> paths;
    for (const Binding& b : a->bindings) paths.push_back(intern(kHandPaths[b.hand] + b.sub));
    return two_call(capacity, count, sources, paths.size(), [&](XrPath& p, std::size_t i) { p = paths[i]; });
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
        const std::string stem = std::string(dir) + "/frame_" + std::to_string(frame) + "_view_" + std::to_string(v);
        std::ofstream out(stem + ".rgba", std::ios::binary);
        out << w << " " << h << "\n";
        for (int row = h - 1; row >= 0; --row)
            out.write(reinterpret_cast<const char*>(&pixels[static_cast<std::size_t>(row) * w * 4]), w * 4);
        g_gl.FramebufferTexture2D(GL_READ_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, 0, 0);
        // XR_KHR_composition_layer_depth: the depth image as floats, "W H nearZ farZ\n" first.
        const auto* depth = find_in_chain<XrCompositionLayerDepthInfoKHR>(layer.views[v].next,
                                                                          XR_TYPE_COMPOSITION_LAYER_DEPTH_INFO_KHR);
        if (!depth) continue;
        const Swapchain* dc = swapchain_of(depth->subImage.swapchain);
        const XrRect2Di& dr = depth->subImage.imageRect;
        g_gl.FramebufferTexture2D(GL_READ_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_TEXTURE_2D,
                                  dc->textures[static_cast<std::size_t>(dc->released)], 0);
        std::vector<float> z(static_cast<std::size_t>(dr.extent.width) * dr.extent.height);
        g_gl.ReadPixels(dr.offset.x, dr.offset.y, dr.extent.width, dr.extent.height, GL_DEPTH_COMPONENT, GL_FLOAT,
                        z.data());
        g_gl.FramebufferTexture2D(GL_READ_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_TEXTURE_2D, 0, 0);
        std::ofstream zout(stem + ".depth", std::ios::binary);
        zout << dr.extent.width << " " << dr.extent.height << " " << depth->nearZ << " " << depth->farZ << "\n";
        for (int row = dr.extent.height - 1; row >= 0; --row)
            zout.write(reinterpret_cast<const char*>(&z[static_cast<std::size_t>(row) * dr.extent.width]),
                       static_cast<std::streamsize>(dr.extent.width * sizeof(float)));
    }
    g_gl.BindFramebuffer(GL_READ_FRAMEBUFFER, static_cast<GLuint>(read_fbo));
    g_gl.DeleteFramebuffers(1, &fbo);
}

// A projection layer as the specification's xrEndFrame checks it: its views, each a released
// image of a live colour swapchain, inside the image; and a view's depth (XR_KHR_composition_
// layer_depth, only with the extension enabled): a released image of a depth swapchain, inside
// it, minDepth < maxDepth within [0, 1], nearZ and farZ different and not NaN.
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
        const auto* depth =
            find_in_chain<XrCompositionLayerDepthInfoKHR>(view.next, XR_TYPE_COMPOSITION_LAYER_DEPTH_INFO_KHR);
        if (!depth) continue;
        if (!enabled("XR_KHR_composition_layer_depth")) return XR_ERROR_VALIDATION_FAILURE;
        const Swapchain* d = swapchain_of(depth->subImage.swapchain);
        if (!d) return XR_ERROR_HANDLE_INVALID;
        if (d->format != GL_DEPTH_COMPONENT24) return XR_ERROR_VALIDATION_FAILURE;
        if (d->released < 0) return XR_ERROR_CALL_ORDER_INVALID;
        const XrRect2Di& dr = depth->subImage.imageRect;
        if (dr.offset.x < 0 || dr.offset.y < 0 || dr.extent.width <= 0 || dr.extent.height <= 0 ||
            static_cast<std::uint32_t>(dr.offset.x + dr.extent.width) > d->width ||
            static_cast<std::uint32_t>(dr.offset.y + dr.extent.height) > d->height)
            return XR_ERROR_SWAPCHAIN_RECT_INVALID;
        if (!(depth->minDepth >= 0 && depth->maxDepth <= 1 && depth->minDepth < depth->maxDepth) ||
            !(depth->nearZ != depth->farZ))
            return XR_ERROR_VALIDATION_FAILURE;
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
    if (n == "xrStringToPath") return give(&StringToPath);
    if (n == "xrPathToString") return give(&PathToString);
    if (n == "xrCreateActionSet") return give(&CreateActionSet);
    if (n == "xrDestroyActionSet") return give(&DestroyActionSet);
    if (n == "xrCreateAction") return give(&CreateAction);
    if (n == "xrDestroyAction") return give(&DestroyAction);
    if (n == "xrSuggestInteractionProfileBindings") return give(&SuggestInteractionProfileBindings);
    if (n == "xrAttachSessionActionSets") return give(&AttachSessionActionSets);
    if (n == "xrGetCurrentInteractionProfile") return give(&GetCurrentInteractionProfile);
    if (n == "xrSyncActions") return give(&SyncActions);
    if (n == "xrGetActionStateBoolean") return give(&GetActionStateBoolean);
    if (n == "xrGetActionStateFloat") return give(&GetActionStateFloat);
    if (n == "xrGetActionStateVector2f") return give(&GetActionStateVector2f);
    if (n == "xrGetActionStatePose") return give(&GetActionStatePose);
    if (n == "xrCreateActionSpace") return give(&CreateActionSpace);
    if (n == "xrApplyHapticFeedback") return give(&ApplyHapticFeedback);
    if (n == "xrStopHapticFeedback") return give(&StopHapticFeedback);
    if (n == "xrEnumerateBoundSourcesForAction") return give(&EnumerateBoundSourcesForAction);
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
