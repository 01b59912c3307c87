// The test runtime's input system (tests/support/xr_test_runtime.cpp) through the real loader,
// with raw OpenXR calls and no Vergence client code: paths, action and action-set names,
// suggested bindings for the five core controller profiles of the specification's 6.4, the
// profile the runtime chooses and its event, scripted inputs read through each action type's
// conversion (11.4), action-set priority, poses of action spaces moving with the configured
// velocity, the stage offset, head motion, haptics and a session that is not focused. Expected
// values come from the specification and from hand calculation, not from the runtime's output.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <utility>
#include <vector>

#include <epoxy/egl.h>
#include <nlohmann/json.hpp>

#define XR_USE_GRAPHICS_API_OPENGL
#define XR_USE_PLATFORM_EGL
#include <openxr/openxr.h>
#include <openxr/openxr_platform.h>

#include "runtime/render/gl_context.h"
#include "tests/support/process.h"
#include "tests/support/xr_test_env.h"

namespace vergence::test {
namespace {

using nlohmann::json;

constexpr XrDuration kPeriod = 10000000;  // 10 ms frames, so t - t0 is easy to work out
const double kHalf = std::sqrt(0.5);
constexpr const char* kSimple = "/interaction_profiles/khr/simple_controller";
constexpr const char* kTouch = "/interaction_profiles/oculus/touch_controller";
constexpr const char* kIndex = "/interaction_profiles/valve/index_controller";
constexpr const char* kVive = "/interaction_profiles/htc/vive_controller";
constexpr const char* kMotion = "/interaction_profiles/microsoft/motion_controller";

// An OpenXR structure of `type`, every other member zero.
template <class T>
T typed(XrStructureType type) {
    T t{};
    t.type = type;
    return t;
}

class XrInputTest : public ::testing::Test {
protected:
    // An instance and a session (IDLE, then READY) against the test runtime configured by `config`.
    void start(const std::string& name, json config) {
        dir_ = scratch_dir(name);
        if (!config.contains("display_period_ns")) config["display_period_ns"] = kPeriod;
        use_xr_test_runtime(dir_, config);
        auto gl = runtime::create_headless_context();
        ASSERT_TRUE(gl) << gl.error().message;
        gl_ = std::move(*gl);
        ASSERT_EQ(create_instance(), XR_SUCCESS);
        auto get = typed<XrSystemGetInfo>(XR_TYPE_SYSTEM_GET_INFO);
        get.formFactor = XR_FORM_FACTOR_HEAD_MOUNTED_DISPLAY;
        ASSERT_EQ(xrGetSystem(instance_, &get, &system_), XR_SUCCESS);
        PFN_xrGetOpenGLGraphicsRequirementsKHR requirements = nullptr;
        ASSERT_EQ(xrGetInstanceProcAddr(instance_, "xrGetOpenGLGraphicsRequirementsKHR",
                                        reinterpret_cast<PFN_xrVoidFunction*>(&requirements)),
                  XR_SUCCESS);
        auto req = typed<XrGraphicsRequirementsOpenGLKHR>(XR_TYPE_GRAPHICS_REQUIREMENTS_OPENGL_KHR);
        ASSERT_EQ(requirements(instance_, system_, &req), XR_SUCCESS);
        auto egl = typed<XrGraphicsBindingEGLMNDX>(XR_TYPE_GRAPHICS_BINDING_EGL_MNDX);
        egl.getProcAddress = eglGetProcAddress;
        egl.display = eglGetCurrentDisplay();
        egl.context = eglGetCurrentContext();
        auto create = typed<XrSessionCreateInfo>(XR_TYPE_SESSION_CREATE_INFO);
        create.next = &egl;
        create.systemId = system_;
        ASSERT_EQ(xrCreateSession(instance_, &create, &session_), XR_SUCCESS);
        local_ = reference_space(XR_REFERENCE_SPACE_TYPE_LOCAL);
    }
    XrResult create_instance() {
        auto info = typed<XrInstanceCreateInfo>(XR_TYPE_INSTANCE_CREATE_INFO);
        std::strcpy(info.applicationInfo.applicationName, "vergence xr input test");
        info.applicationInfo.apiVersion = XR_CURRENT_API_VERSION;
        const char* extensions[] = {"XR_KHR_opengl_enable", "XR_MNDX_egl_enable"};
        info.enabledExtensionCount = 2;
        info.enabledExtensionNames = extensions;
        return xrCreateInstance(&info, &instance_);
    }
    void TearDown() override {
        if (session_ != XR_NULL_HANDLE) xrDestroySession(session_);
        if (instance_ != XR_NULL_HANDLE) xrDestroyInstance(instance_);
        gl_.reset();
        unsetenv("XR_RUNTIME_JSON");
        unsetenv("VERGENCE_XR_TEST_CONFIG");
    }

    XrPath path(const std::string& s) {
        XrPath p = XR_NULL_PATH;
        EXPECT_EQ(xrStringToPath(instance_, s.c_str(), &p), XR_SUCCESS) << s;
        return p;
    }
    XrSpace reference_space(XrReferenceSpaceType type) {
        auto info = typed<XrReferenceSpaceCreateInfo>(XR_TYPE_REFERENCE_SPACE_CREATE_INFO);
        info.referenceSpaceType = type;
        info.poseInReferenceSpace.orientation.w = 1;
        XrSpace s = XR_NULL_HANDLE;
        EXPECT_EQ(xrCreateReferenceSpace(session_, &info, &s), XR_SUCCESS);
        return s;
    }
    XrActionSet action_set(const char* name = "gameplay", std::uint32_t priority = 0) {
        auto info = typed<XrActionSetCreateInfo>(XR_TYPE_ACTION_SET_CREATE_INFO);
        std::strcpy(info.actionSetName, name);
        std::strcpy(info.localizedActionSetName, name);
        info.priority = priority;
        XrActionSet set = XR_NULL_HANDLE;
        EXPECT_EQ(xrCreateActionSet(instance_, &info, &set), XR_SUCCESS) << name;
        return set;
    }
    // An action with the two hands as subaction paths.
    XrResult create_action(XrActionSet set, const char* name, XrActionType type, XrAction& out) {
        auto info = typed<XrActionCreateInfo>(XR_TYPE_ACTION_CREATE_INFO);
        std::strcpy(info.actionName, name);
        std::strcpy(info.localizedActionName, name);
        info.actionType = type;
        const XrPath hands[] = {left_(), right_()};
        info.countSubactionPaths = 2;
        info.subactionPaths = hands;
        return xrCreateAction(set, &info, &out);
    }
    XrAction action(XrActionSet set, const char* name, XrActionType type) {
        XrAction a = XR_NULL_HANDLE;
        EXPECT_EQ(create_action(set, name, type, a), XR_SUCCESS) << name;
        return a;
    }
    XrResult suggest(const char* profile, const std::vector<std::pair<XrAction, std::string>>& bindings) {
        std::vector<XrActionSuggestedBinding> b;
        for (const auto& [a, p] : bindings) b.push_back({a, path(p)});
        auto info = typed<XrInteractionProfileSuggestedBinding>(XR_TYPE_INTERACTION_PROFILE_SUGGESTED_BINDING);
        info.interactionProfile = path(profile);
        info.countSuggestedBindings = static_cast<std::uint32_t>(b.size());
        info.suggestedBindings = b.data();
        return xrSuggestInteractionProfileBindings(instance_, &info);
    }
    XrResult attach(XrActionSet set) { return attach(std::vector<XrActionSet>{set}); }
    XrResult attach(std::vector<XrActionSet> sets) {
        auto info = typed<XrSessionActionSetsAttachInfo>(XR_TYPE_SESSION_ACTION_SETS_ATTACH_INFO);
        info.countActionSets = static_cast<std::uint32_t>(sets.size());
        info.actionSets = sets.data();
        return xrAttachSessionActionSets(session_, &info);
    }
    void begin() {
        auto info = typed<XrSessionBeginInfo>(XR_TYPE_SESSION_BEGIN_INFO);
        info.primaryViewConfigurationType = XR_VIEW_CONFIGURATION_TYPE_PRIMARY_STEREO;
        ASSERT_EQ(xrBeginSession(session_, &info), XR_SUCCESS);
    }
    // One frame, waited, begun and ended with no layers; its predicted display time.
    XrTime frame() {
        auto state = typed<XrFrameState>(XR_TYPE_FRAME_STATE);
        EXPECT_EQ(xrWaitFrame(session_, nullptr, &state), XR_SUCCESS);
        EXPECT_EQ(xrBeginFrame(session_, nullptr), XR_SUCCESS);
        auto end = typed<XrFrameEndInfo>(XR_TYPE_FRAME_END_INFO);
        end.displayTime = state.predictedDisplayTime;
        end.environmentBlendMode = XR_ENVIRONMENT_BLEND_MODE_OPAQUE;
        EXPECT_EQ(xrEndFrame(session_, &end), XR_SUCCESS);
        times_.push_back(state.predictedDisplayTime);
        return state.predictedDisplayTime;
    }
    XrResult sync(XrActionSet set, XrPath subaction = XR_NULL_PATH) { return sync({{set, subaction}}); }
    XrResult sync(std::vector<XrActiveActionSet> active) {
        auto info = typed<XrActionsSyncInfo>(XR_TYPE_ACTIONS_SYNC_INFO);
        info.countActiveActionSets = static_cast<std::uint32_t>(active.size());
        info.activeActionSets = active.data();
        return xrSyncActions(session_, &info);
    }
    XrActionStateBoolean boolean(XrAction a, XrPath subaction = XR_NULL_PATH) {
        XrActionStateGetInfo info{XR_TYPE_ACTION_STATE_GET_INFO, nullptr, a, subaction};
        auto s = typed<XrActionStateBoolean>(XR_TYPE_ACTION_STATE_BOOLEAN);
        EXPECT_EQ(xrGetActionStateBoolean(session_, &info, &s), XR_SUCCESS);
        return s;
    }
    XrActionStateFloat scalar(XrAction a, XrPath subaction = XR_NULL_PATH) {
        XrActionStateGetInfo info{XR_TYPE_ACTION_STATE_GET_INFO, nullptr, a, subaction};
        auto s = typed<XrActionStateFloat>(XR_TYPE_ACTION_STATE_FLOAT);
        EXPECT_EQ(xrGetActionStateFloat(session_, &info, &s), XR_SUCCESS);
        return s;
    }
    XrActionStateVector2f vector(XrAction a, XrPath subaction = XR_NULL_PATH) {
        XrActionStateGetInfo info{XR_TYPE_ACTION_STATE_GET_INFO, nullptr, a, subaction};
        auto s = typed<XrActionStateVector2f>(XR_TYPE_ACTION_STATE_VECTOR2F);
        EXPECT_EQ(xrGetActionStateVector2f(session_, &info, &s), XR_SUCCESS);
        return s;
    }
    XrSpaceLocation locate(XrSpace space, XrSpace base, XrTime t) {
        auto l = typed<XrSpaceLocation>(XR_TYPE_SPACE_LOCATION);
        EXPECT_EQ(xrLocateSpace(space, base, t, &l), XR_SUCCESS);
        return l;
    }
    // The events queued so far, by type.
    std::vector<XrStructureType> events() {
        std::vector<XrStructureType> out;
        for (;;) {
            auto e = typed<XrEventDataBuffer>(XR_TYPE_EVENT_DATA_BUFFER);
            if (xrPollEvent(instance_, &e) != XR_SUCCESS) return out;
            out.push_back(e.type);
        }
    }
    XrPath profile_of(const char* top) {
        auto s = typed<XrInteractionProfileState>(XR_TYPE_INTERACTION_PROFILE_STATE);
        EXPECT_EQ(xrGetCurrentInteractionProfile(session_, path(top), &s), XR_SUCCESS);
        return s.interactionProfile;
    }
    XrPath left_() { return path("/user/hand/left"); }
    XrPath right_() { return path("/user/hand/right"); }

    std::string dir_;
    std::unique_ptr<runtime::GlContext> gl_;
    XrInstance instance_ = XR_NULL_HANDLE;
    XrSystemId system_ = XR_NULL_SYSTEM_ID;
    XrSession session_ = XR_NULL_HANDLE;
    XrSpace local_ = XR_NULL_HANDLE;
    std::vector<XrTime> times_;  // each frame's predicted display time
};

// v rotated by q, through q's rotation matrix (a formula apart from the runtime's).
std::array<double, 3> rotated(const XrQuaternionf& q, std::array<double, 3> v) {
    const double x = q.x, y = q.y, z = q.z, w = q.w;
    const double m[3][3] = {{1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)},
                            {2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)},
                            {2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)}};
    return {m[0][0] * v[0] + m[0][1] * v[1] + m[0][2] * v[2], m[1][0] * v[0] + m[1][1] * v[1] + m[1][2] * v[2],
            m[2][0] * v[0] + m[2][1] * v[1] + m[2][2] * v[2]};
}

void expect_pose(const XrPosef& p, std::array<double, 3> position, std::array<double, 4> orientation,
                 const std::string& what) {
    EXPECT_NEAR(p.position.x, position[0], 1e-5) << what;
    EXPECT_NEAR(p.position.y, position[1], 1e-5) << what;
    EXPECT_NEAR(p.position.z, position[2], 1e-5) << what;
    EXPECT_NEAR(p.orientation.x, orientation[0], 1e-5) << what;
    EXPECT_NEAR(p.orientation.y, orientation[1], 1e-5) << what;
    EXPECT_NEAR(p.orientation.z, orientation[2], 1e-5) << what;
    EXPECT_NEAR(p.orientation.w, orientation[3], 1e-5) << what;
}

constexpr XrSpaceLocationFlags kLocated =
    XR_SPACE_LOCATION_ORIENTATION_VALID_BIT | XR_SPACE_LOCATION_POSITION_VALID_BIT |
    XR_SPACE_LOCATION_ORIENTATION_TRACKED_BIT | XR_SPACE_LOCATION_POSITION_TRACKED_BIT;

// 6.2: well-formed paths only; one XrPath per string; xrPathToString's two calls.
TEST_F(XrInputTest, PathsAreWellFormedAndRoundTrip) {
    ASSERT_NO_FATAL_FAILURE(start("xr_input_paths", json::object()));
    const XrPath p = path("/user/hand/left/input/select/click");
    EXPECT_EQ(path("/user/hand/left/input/select/click"), p);
    EXPECT_NE(path("/user/hand/right/input/select/click"), p);
    std::uint32_t n = 0;
    ASSERT_EQ(xrPathToString(instance_, p, 0, &n, nullptr), XR_SUCCESS);
    EXPECT_EQ(n, std::strlen("/user/hand/left/input/select/click") + 1);
    std::vector<char> buffer(n);
    ASSERT_EQ(xrPathToString(instance_, p, n, &n, buffer.data()), XR_SUCCESS);
    EXPECT_STREQ(buffer.data(), "/user/hand/left/input/select/click");
    for (const char* bad : {"user/hand", "/user//hand", "/user/hand/", "/user/Hand", "/user/./x", "/user/..",
                            "/user/hand left", "/", ""}) {
        XrPath q = XR_NULL_PATH;
        EXPECT_EQ(xrStringToPath(instance_, bad, &q), XR_ERROR_PATH_FORMAT_INVALID) << bad;
    }
    EXPECT_EQ(path("/a.b/c-d_e/..f"), path("/a.b/c-d_e/..f"));  // periods among other characters are fine
    EXPECT_EQ(xrPathToString(instance_, p + 1000, 0, &n, nullptr), XR_ERROR_PATH_INVALID);
    EXPECT_EQ(xrPathToString(instance_, XR_NULL_PATH, 0, &n, nullptr), XR_ERROR_PATH_INVALID);
}

// 11.2 and 11.3: names are one level of a well-formed path, unique among live siblings, and so
// are localized names; a destroyed one frees its names.
TEST_F(XrInputTest, ActionAndActionSetNamesFollowTheRules) {
    ASSERT_NO_FATAL_FAILURE(start("xr_input_names", json::object()));
    auto info = typed<XrActionSetCreateInfo>(XR_TYPE_ACTION_SET_CREATE_INFO);
    XrActionSet set = XR_NULL_HANDLE;
    std::strcpy(info.localizedActionSetName, "Gameplay");
    std::strcpy(info.actionSetName, "");
    EXPECT_EQ(xrCreateActionSet(instance_, &info, &set), XR_ERROR_NAME_INVALID);
    for (const char* bad : {"Gameplay", "game/play", "game play", ".."}) {
        std::strcpy(info.actionSetName, bad);
        EXPECT_EQ(xrCreateActionSet(instance_, &info, &set), XR_ERROR_PATH_FORMAT_INVALID) << bad;
    }
    std::strcpy(info.actionSetName, "gameplay-1_a.b");
    std::strcpy(info.localizedActionSetName, "");
    EXPECT_EQ(xrCreateActionSet(instance_, &info, &set), XR_ERROR_LOCALIZED_NAME_INVALID);
    std::strcpy(info.localizedActionSetName, "Gameplay");
    ASSERT_EQ(xrCreateActionSet(instance_, &info, &set), XR_SUCCESS);
    XrActionSet other = XR_NULL_HANDLE;
    std::strcpy(info.localizedActionSetName, "Other");
    EXPECT_EQ(xrCreateActionSet(instance_, &info, &other), XR_ERROR_NAME_DUPLICATED);
    std::strcpy(info.actionSetName, "menu");
    std::strcpy(info.localizedActionSetName, "Gameplay");
    EXPECT_EQ(xrCreateActionSet(instance_, &info, &other), XR_ERROR_LOCALIZED_NAME_DUPLICATED);

    XrAction a = XR_NULL_HANDLE, b = XR_NULL_HANDLE;
    EXPECT_EQ(create_action(set, "Fire", XR_ACTION_TYPE_BOOLEAN_INPUT, a), XR_ERROR_PATH_FORMAT_INVALID);
    EXPECT_EQ(create_action(set, "", XR_ACTION_TYPE_BOOLEAN_INPUT, a), XR_ERROR_NAME_INVALID);
    ASSERT_EQ(create_action(set, "fire", XR_ACTION_TYPE_BOOLEAN_INPUT, a), XR_SUCCESS);
    EXPECT_EQ(create_action(set, "fire", XR_ACTION_TYPE_FLOAT_INPUT, b), XR_ERROR_NAME_DUPLICATED);
    auto ai = typed<XrActionCreateInfo>(XR_TYPE_ACTION_CREATE_INFO);
    std::strcpy(ai.actionName, "shoot");
    std::strcpy(ai.localizedActionName, "fire");  // create_action's localized name is its name
    ai.actionType = XR_ACTION_TYPE_BOOLEAN_INPUT;
    EXPECT_EQ(xrCreateAction(set, &ai, &b), XR_ERROR_LOCALIZED_NAME_DUPLICATED);
    // Subaction paths: top-level user paths only, each once.
    std::strcpy(ai.localizedActionName, "Shoot");
    const XrPath twice[] = {left_(), left_()};
    ai.countSubactionPaths = 2;
    ai.subactionPaths = twice;
    EXPECT_EQ(xrCreateAction(set, &ai, &b), XR_ERROR_PATH_UNSUPPORTED);
    const XrPath below[] = {path("/user/hand/left/input")};
    ai.countSubactionPaths = 1;
    ai.subactionPaths = below;
    EXPECT_EQ(xrCreateAction(set, &ai, &b), XR_ERROR_PATH_UNSUPPORTED);
    // The same name in another set is no duplicate; a destroyed action frees its name.
    XrAction c = XR_NULL_HANDLE;
    EXPECT_EQ(create_action(action_set("menu"), "fire", XR_ACTION_TYPE_BOOLEAN_INPUT, c), XR_SUCCESS);
    ASSERT_EQ(xrDestroyAction(a), XR_SUCCESS);
    EXPECT_EQ(create_action(set, "fire", XR_ACTION_TYPE_BOOLEAN_INPUT, a), XR_SUCCESS);
}

// Every component path 6.4 lists for the five profiles, on the hands it lists it for, and the
// parents of 2D inputs, each bound to an action of a type that can read it.
TEST_F(XrInputTest, SuggestedBindingsForTheFiveProfilesAreAccepted) {
    ASSERT_NO_FATAL_FAILURE(start("xr_input_profiles", json::object()));
    const XrActionSet set = action_set();
    const XrAction b = action(set, "b", XR_ACTION_TYPE_BOOLEAN_INPUT), f = action(set, "f", XR_ACTION_TYPE_FLOAT_INPUT),
                   v = action(set, "v", XR_ACTION_TYPE_VECTOR2F_INPUT), p = action(set, "p", XR_ACTION_TYPE_POSE_INPUT),
                   h = action(set, "h", XR_ACTION_TYPE_VIBRATION_OUTPUT);
    struct Listed {
        const char* profile;
        std::vector<std::string> both, left = {}, right = {};
    };
    const std::vector<Listed> spec = {
        {kSimple, {"input/select/click", "input/menu/click", "input/grip/pose", "input/aim/pose", "output/haptic"}},
        {kVive,
         {"input/system/click", "input/squeeze/click", "input/menu/click", "input/trigger/click", "input/trigger/value",
          "input/trackpad/x", "input/trackpad/y", "input/trackpad/click", "input/trackpad/touch", "input/grip/pose",
          "input/aim/pose", "output/haptic", "input/trackpad"}},
        {kMotion,
         {"input/menu/click", "input/squeeze/click", "input/trigger/value", "input/thumbstick/x", "input/thumbstick/y",
          "input/thumbstick/click", "input/trackpad/x", "input/trackpad/y", "input/trackpad/click",
          "input/trackpad/touch", "input/grip/pose", "input/aim/pose", "output/haptic", "input/thumbstick",
          "input/trackpad"}},
        {kTouch,
         {"input/squeeze/value", "input/trigger/value", "input/trigger/touch", "input/thumbstick/x",
          "input/thumbstick/y", "input/thumbstick/click", "input/thumbstick/touch", "input/thumbrest/touch",
          "input/grip/pose", "input/aim/pose", "output/haptic", "input/thumbstick"},
         {"input/x/click", "input/x/touch", "input/y/click", "input/y/touch", "input/menu/click"},
         {"input/a/click", "input/a/touch", "input/b/click", "input/b/touch", "input/system/click"}},
        {kIndex, {"input/system/click",  "input/system/touch",     "input/a/click",          "input/a/touch",
                  "input/b/click",       "input/b/touch",          "input/squeeze/value",    "input/squeeze/force",
                  "input/trigger/click", "input/trigger/value",    "input/trigger/touch",    "input/thumbstick/x",
                  "input/thumbstick/y",  "input/thumbstick/click", "input/thumbstick/touch", "input/trackpad/x",
                  "input/trackpad/y",    "input/trackpad/force",   "input/trackpad/touch",   "input/grip/pose",
                  "input/aim/pose",      "output/haptic",          "input/thumbstick",       "input/trackpad"}},
    };
    auto reader = [&](const std::string& sub) {
        const std::string last = sub.substr(sub.rfind('/') + 1);
        if (last == "click" || last == "touch") return b;
        if (last == "pose") return p;
        if (last == "haptic") return h;
        if (last == "thumbstick" || last == "trackpad") return v;
        return f;
    };
    for (const Listed& l : spec) {
        std::vector<std::pair<XrAction, std::string>> bindings;
        for (int side = 0; side < 2; ++side) {
            const std::string hand = side == 0 ? "/user/hand/left/" : "/user/hand/right/";
            for (const auto* list : {&l.both, side == 0 ? &l.left : &l.right})
                for (const std::string& sub : *list) bindings.emplace_back(reader(sub), hand + sub);
        }
        EXPECT_EQ(suggest(l.profile, bindings), XR_SUCCESS) << l.profile;
    }
}

// xrSuggestInteractionProfileBindings refuses what 6.4 does not list; attaching freezes the sets.
TEST_F(XrInputTest, BindingsOutsideTheProfilesAndLateChangesAreRefused) {
    ASSERT_NO_FATAL_FAILURE(start("xr_input_bad_bindings", json::object()));
    const XrActionSet set = action_set();
    const XrAction fire = action(set, "fire", XR_ACTION_TYPE_BOOLEAN_INPUT);
    EXPECT_EQ(suggest(kSimple, {{fire, "/user/hand/left/input/a/click"}}), XR_ERROR_PATH_UNSUPPORTED);
    EXPECT_EQ(suggest(kSimple, {{fire, "/user/hand/left/input/trigger/value"}}), XR_ERROR_PATH_UNSUPPORTED);
    EXPECT_EQ(suggest(kSimple, {{fire, "/user/head/input/select/click"}}), XR_ERROR_PATH_UNSUPPORTED);
    EXPECT_EQ(suggest(kVive, {{fire, "/user/hand/left/input/thumbstick"}}), XR_ERROR_PATH_UNSUPPORTED);
    EXPECT_EQ(suggest(kTouch, {{fire, "/user/hand/right/input/x/click"}}), XR_ERROR_PATH_UNSUPPORTED);
    EXPECT_EQ(suggest(kTouch, {{fire, "/user/hand/left/input/x/click"}}), XR_SUCCESS);
    EXPECT_EQ(suggest("/interaction_profiles/khr/joystick", {{fire, "/user/hand/left/input/select/click"}}),
              XR_ERROR_PATH_UNSUPPORTED);
    // One bad binding refuses the whole suggestion.
    EXPECT_EQ(suggest(kSimple, {{fire, "/user/hand/left/input/select/click"}, {fire, "/user/hand/left/input/b/click"}}),
              XR_ERROR_PATH_UNSUPPORTED);

    ASSERT_EQ(attach(set), XR_SUCCESS);
    EXPECT_EQ(suggest(kSimple, {{fire, "/user/hand/left/input/select/click"}}), XR_ERROR_ACTIONSETS_ALREADY_ATTACHED);
    XrAction late = XR_NULL_HANDLE;
    EXPECT_EQ(create_action(set, "late", XR_ACTION_TYPE_BOOLEAN_INPUT, late), XR_ERROR_ACTIONSETS_ALREADY_ATTACHED);
    EXPECT_EQ(attach(action_set("menu")), XR_ERROR_ACTIONSETS_ALREADY_ATTACHED);
}

// The profile is chosen by the first xrSyncActions after attaching (11.4), with one
// XR_TYPE_EVENT_DATA_INTERACTION_PROFILE_CHANGED; before then it is XR_NULL_PATH.
TEST_F(XrInputTest, TheConfiguredProfileIsChosenAtTheFirstSync) {
    ASSERT_NO_FATAL_FAILURE(start("xr_input_profile_event", {{"interaction_profile", kTouch}}));
    const XrActionSet set = action_set();
    const XrAction fire = action(set, "fire", XR_ACTION_TYPE_BOOLEAN_INPUT);
    ASSERT_EQ(suggest(kSimple, {{fire, "/user/hand/right/input/select/click"}}), XR_SUCCESS);
    ASSERT_EQ(suggest(kTouch, {{fire, "/user/hand/right/input/a/click"}}), XR_SUCCESS);
    auto state = typed<XrInteractionProfileState>(XR_TYPE_INTERACTION_PROFILE_STATE);
    EXPECT_EQ(xrGetCurrentInteractionProfile(session_, right_(), &state), XR_ERROR_ACTIONSET_NOT_ATTACHED);
    ASSERT_EQ(attach(set), XR_SUCCESS);
    EXPECT_EQ(profile_of("/user/hand/right"), XR_NULL_PATH);
    ASSERT_NO_FATAL_FAILURE(begin());
    frame();
    const auto before = events();
    EXPECT_EQ(std::count(before.begin(), before.end(), XR_TYPE_EVENT_DATA_INTERACTION_PROFILE_CHANGED), 0);
    ASSERT_EQ(sync(set), XR_SUCCESS);
    EXPECT_EQ(events(), std::vector<XrStructureType>{XR_TYPE_EVENT_DATA_INTERACTION_PROFILE_CHANGED});
    EXPECT_EQ(profile_of("/user/hand/left"), path(kTouch));
    EXPECT_EQ(profile_of("/user/hand/right"), path(kTouch));
    EXPECT_EQ(profile_of("/user/head"), XR_NULL_PATH);
    EXPECT_EQ(xrGetCurrentInteractionProfile(session_, path("/user/hand"), &state), XR_ERROR_PATH_UNSUPPORTED);
    frame();
    ASSERT_EQ(sync(set), XR_SUCCESS);
    EXPECT_TRUE(events().empty());
    // The bound source, by its full path.
    XrBoundSourcesForActionEnumerateInfo info{XR_TYPE_BOUND_SOURCES_FOR_ACTION_ENUMERATE_INFO, nullptr, fire};
    std::uint32_t n = 0;
    ASSERT_EQ(xrEnumerateBoundSourcesForAction(session_, &info, 0, &n, nullptr), XR_SUCCESS);
    ASSERT_EQ(n, 1u);
    XrPath source = XR_NULL_PATH;
    ASSERT_EQ(xrEnumerateBoundSourcesForAction(session_, &info, 1, &n, &source), XR_SUCCESS);
    EXPECT_EQ(source, path("/user/hand/right/input/a/click"));
}

// No suggestion for the configured profile: nothing is bound, no event, actions inactive.
TEST_F(XrInputTest, AProfileWithoutSuggestionsBindsNothing) {
    ASSERT_NO_FATAL_FAILURE(start("xr_input_unsuggested", {{"interaction_profile", kIndex}}));
    const XrActionSet set = action_set();
    const XrAction fire = action(set, "fire", XR_ACTION_TYPE_BOOLEAN_INPUT);
    ASSERT_EQ(suggest(kSimple, {{fire, "/user/hand/right/input/select/click"}}), XR_SUCCESS);
    ASSERT_EQ(attach(set), XR_SUCCESS);
    ASSERT_NO_FATAL_FAILURE(begin());
    frame();
    ASSERT_EQ(sync(set), XR_SUCCESS);
    const auto seen = events();
    EXPECT_EQ(std::count(seen.begin(), seen.end(), XR_TYPE_EVENT_DATA_INTERACTION_PROFILE_CHANGED), 0);
    EXPECT_EQ(profile_of("/user/hand/right"), XR_NULL_PATH);
    EXPECT_FALSE(boolean(fire).isActive);
}

// A trigger held at 0.9 over frames [3, 6), read as a boolean: pressed in frames 3, 4, 5;
// changed at 3 and 6, each change at that frame's time; the left hand has no binding.
TEST_F(XrInputTest, AScriptedTriggerReadsAtItsFrames) {
    ASSERT_NO_FATAL_FAILURE(start(
        "xr_input_trigger",
        {{"interaction_profile", kTouch},
         {"inputs",
          {{{"path", "/user/hand/right/input/trigger/value"}, {"value", 0.9}, {"from_frame", 3}, {"to_frame", 6}}}}}));
    const XrActionSet set = action_set();
    const XrAction fire = action(set, "fire", XR_ACTION_TYPE_BOOLEAN_INPUT);
    ASSERT_EQ(suggest(kTouch, {{fire, "/user/hand/right/input/trigger/value"}}), XR_SUCCESS);
    ASSERT_EQ(attach(set), XR_SUCCESS);
    ASSERT_NO_FATAL_FAILURE(begin());
    for (int n = 0; n < 9; ++n) {
        frame();
        ASSERT_EQ(sync(set), XR_SUCCESS);
        const XrActionStateBoolean s = boolean(fire), right = boolean(fire, right_()), left = boolean(fire, left_());
        EXPECT_TRUE(s.isActive) << n;
        EXPECT_EQ(s.currentState, n >= 3 && n < 6 ? XR_TRUE : XR_FALSE) << n;
        EXPECT_EQ(s.changedSinceLastSync, n == 3 || n == 6 ? XR_TRUE : XR_FALSE) << n;
        // Active since frame 0, changed at 3 and at 6.
        EXPECT_EQ(s.lastChangeTime, times_[n < 3 ? 0 : n < 6 ? 3 : 6]) << n;
        EXPECT_EQ(right.currentState, s.currentState) << n;
        EXPECT_FALSE(left.isActive) << n;
        EXPECT_FALSE(left.currentState) << n;
    }
    EXPECT_EQ(times_[8] - times_[0], 8 * kPeriod);
}

// 11.4's conversions, on the Index controller's left hand: a float from a click (0 or 1); a
// boolean from a parent without a click (its value, thresholded: on above 0.7, off below 0.3);
// a float from a parent (its value, not its click); a boolean from a parent (its click, not its
// value); a touch.
TEST_F(XrInputTest, InputsConvertToTheirActionsTypes) {
    const std::string hand = "/user/hand/left/input/";
    auto in = [&](const std::string& sub, json value, int from, int to = 1000) {
        return json{{"path", hand + sub}, {"value", value}, {"from_frame", from}, {"to_frame", to}};
    };
    ASSERT_NO_FATAL_FAILURE(
        start("xr_input_conversions",
              {{"interaction_profile", kIndex},
               {"inputs",
                {in("a/click", true, 1, 3), in("squeeze/value", 0.5, 1, 2), in("squeeze/value", 0.8, 2, 3),
                 in("squeeze/value", 0.5, 3, 4), in("squeeze/value", 0.2, 4, 5), in("squeeze/value", 0.5, 5, 6),
                 in("trigger/value", 0.9, 1), in("trigger/click", true, 2), in("thumbstick/touch", true, 2, 3)}}}));
    const XrActionSet set = action_set();
    const XrAction grab = action(set, "grab", XR_ACTION_TYPE_FLOAT_INPUT),
                   squeeze = action(set, "squeeze", XR_ACTION_TYPE_BOOLEAN_INPUT),
                   pull = action(set, "pull", XR_ACTION_TYPE_FLOAT_INPUT),
                   select = action(set, "select", XR_ACTION_TYPE_BOOLEAN_INPUT),
                   touching = action(set, "touching", XR_ACTION_TYPE_BOOLEAN_INPUT);
    ASSERT_EQ(suggest(kIndex, {{grab, hand + "a/click"},
                               {squeeze, hand + "squeeze"},
                               {pull, hand + "trigger"},
                               {select, hand + "trigger"},
                               {touching, hand + "thumbstick/touch"}}),
              XR_SUCCESS);
    ASSERT_EQ(attach(set), XR_SUCCESS);
    ASSERT_NO_FATAL_FAILURE(begin());
    const float grab_at[] = {0, 1, 1, 0, 0, 0};
    const bool squeeze_at[] = {false, false, true, true, false, false};  // 0, .5, .8, .5, .2, .5
    const float pull_at[] = {0, 0.9f, 0.9f, 0.9f, 0.9f, 0.9f};
    const bool select_at[] = {false, false, true, true, true, true};
    const bool touching_at[] = {false, false, true, false, false, false};
    for (int n = 0; n < 6; ++n) {
        frame();
        ASSERT_EQ(sync(set), XR_SUCCESS);
        EXPECT_EQ(scalar(grab).currentState, grab_at[n]) << n;
        EXPECT_EQ(boolean(squeeze).currentState, squeeze_at[n] ? XR_TRUE : XR_FALSE) << n;
        EXPECT_FLOAT_EQ(scalar(pull).currentState, pull_at[n]) << n;
        EXPECT_EQ(boolean(select).currentState, select_at[n] ? XR_TRUE : XR_FALSE) << n;
        EXPECT_EQ(boolean(touching).currentState, touching_at[n] ? XR_TRUE : XR_FALSE) << n;
    }
    // The wrong getter for an action's type.
    XrActionStateGetInfo info{XR_TYPE_ACTION_STATE_GET_INFO, nullptr, grab, XR_NULL_PATH};
    auto b = typed<XrActionStateBoolean>(XR_TYPE_ACTION_STATE_BOOLEAN);
    EXPECT_EQ(xrGetActionStateBoolean(session_, &info, &b), XR_ERROR_ACTION_TYPE_MISMATCH);
    info.subactionPath = path("/user/head");
    auto f = typed<XrActionStateFloat>(XR_TYPE_ACTION_STATE_FLOAT);
    EXPECT_EQ(xrGetActionStateFloat(session_, &info, &f), XR_ERROR_PATH_UNSUPPORTED);  // not one of its subaction paths
}

// A thumbstick as a vector (its parent path, 11.4), one axis as a float; a vector bound to an
// axis instead of a parent stays unbound.
TEST_F(XrInputTest, AThumbstickReadsAsAVector) {
    ASSERT_NO_FATAL_FAILURE(start(
        "xr_input_thumbstick",
        {{"interaction_profile", kIndex},
         {"inputs", {{{"path", "/user/hand/right/input/thumbstick"}, {"x", 0.3}, {"y", -0.4}, {"from_frame", 1}}}}}));
    const XrActionSet set = action_set();
    const XrAction move = action(set, "move", XR_ACTION_TYPE_VECTOR2F_INPUT),
                   turn = action(set, "turn", XR_ACTION_TYPE_FLOAT_INPUT),
                   axis = action(set, "axis", XR_ACTION_TYPE_VECTOR2F_INPUT);
    ASSERT_EQ(suggest(kIndex, {{move, "/user/hand/right/input/thumbstick"},
                               {turn, "/user/hand/right/input/thumbstick/x"},
                               {axis, "/user/hand/right/input/thumbstick/x"}}),
              XR_SUCCESS);
    ASSERT_EQ(attach(set), XR_SUCCESS);
    ASSERT_NO_FATAL_FAILURE(begin());
    frame();
    ASSERT_EQ(sync(set), XR_SUCCESS);
    XrActionStateVector2f v = vector(move);
    EXPECT_TRUE(v.isActive);
    EXPECT_EQ(v.currentState.x, 0.0f);
    EXPECT_EQ(v.currentState.y, 0.0f);
    frame();
    ASSERT_EQ(sync(set), XR_SUCCESS);
    v = vector(move);
    EXPECT_FLOAT_EQ(v.currentState.x, 0.3f);
    EXPECT_FLOAT_EQ(v.currentState.y, -0.4f);
    EXPECT_TRUE(v.changedSinceLastSync);
    EXPECT_EQ(v.lastChangeTime, times_[1]);
    EXPECT_FLOAT_EQ(scalar(turn).currentState, 0.3f);
    EXPECT_FALSE(vector(axis).isActive);
    EXPECT_FALSE(vector(move, left_()).isActive);
    frame();
    ASSERT_EQ(sync(set), XR_SUCCESS);
    EXPECT_FALSE(vector(move).changedSinceLastSync);
}

// 11.2: an active set of higher priority that reads the same input source (identifier, any
// component) on the same hand hides the lower one's binding there; the other hand and other
// sources are unaffected, and without the higher set active the lower one reads again.
TEST_F(XrInputTest, AHigherPrioritySetHidesTheSameSource) {
    ASSERT_NO_FATAL_FAILURE(
        start("xr_input_priority", {{"interaction_profile", kIndex},
                                    {"inputs",
                                     {{{"path", "/user/hand/right/input/trigger/value"}, {"value", 1.0}},
                                      {{"path", "/user/hand/right/input/trigger/click"}, {"value", true}},
                                      {{"path", "/user/hand/left/input/trigger/value"}, {"value", 1.0}}}}}));
    const XrActionSet game = action_set("gameplay", 0), menu = action_set("menu", 1);
    const XrAction fire = action(game, "fire", XR_ACTION_TYPE_BOOLEAN_INPUT),
                   jump = action(game, "jump", XR_ACTION_TYPE_BOOLEAN_INPUT),
                   select = action(menu, "select", XR_ACTION_TYPE_BOOLEAN_INPUT);
    ASSERT_EQ(suggest(kIndex, {{fire, "/user/hand/right/input/trigger/value"},
                               {fire, "/user/hand/left/input/trigger/value"},
                               {jump, "/user/hand/right/input/a/click"},
                               {select, "/user/hand/right/input/trigger/click"}}),
              XR_SUCCESS);
    ASSERT_EQ(attach({game, menu}), XR_SUCCESS);
    ASSERT_NO_FATAL_FAILURE(begin());
    frame();
    ASSERT_EQ(sync({{game, XR_NULL_PATH}, {menu, XR_NULL_PATH}}), XR_SUCCESS);
    EXPECT_TRUE(boolean(select).currentState);
    EXPECT_FALSE(boolean(fire, right_()).isActive);
    EXPECT_TRUE(boolean(fire, left_()).currentState);
    EXPECT_TRUE(boolean(jump).isActive);
    frame();
    ASSERT_EQ(sync(game), XR_SUCCESS);
    EXPECT_TRUE(boolean(fire, right_()).currentState);
    EXPECT_FALSE(boolean(select).isActive);
}

// A grip at p with orientation q moving at v: at time t it is at p + v (t - t0), t0 the first
// frame's predicted display time; an offset in the action space turns with q. A hand left at
// its default stays there; a hand the action is not bound on cannot be located.
TEST_F(XrInputTest, AGripPoseMovesWithItsVelocity) {
    ASSERT_NO_FATAL_FAILURE(
        start("xr_input_grip", {{"hands",
                                 {{"right",
                                   {{"grip", {{"position", {0.1, 1.2, -0.3}}, {"orientation", {0, 0.6, 0, 0.8}}}},
                                    {"velocity_m_s", {0.5, 0, -0.25}}}}}}}));
    const XrActionSet set = action_set();
    const XrAction hand = action(set, "hand", XR_ACTION_TYPE_POSE_INPUT),
                   aim = action(set, "aim", XR_ACTION_TYPE_POSE_INPUT);
    ASSERT_EQ(suggest(kSimple, {{hand, "/user/hand/right/input/grip/pose"}, {aim, "/user/hand/left/input/aim"}}),
              XR_SUCCESS);
    ASSERT_EQ(attach(set), XR_SUCCESS);
    XrActionSpaceCreateInfo info{XR_TYPE_ACTION_SPACE_CREATE_INFO, nullptr, hand, right_(), {{0, 0, 0, 1}, {0, 0, 0}}};
    XrSpace right = XR_NULL_HANDLE, offset = XR_NULL_HANDLE, left = XR_NULL_HANDLE, left_aim = XR_NULL_HANDLE;
    ASSERT_EQ(xrCreateActionSpace(session_, &info, &right), XR_SUCCESS);
    info.poseInActionSpace.position = {0, 0, -0.1f};
    ASSERT_EQ(xrCreateActionSpace(session_, &info, &offset), XR_SUCCESS);
    info.subactionPath = left_();
    info.poseInActionSpace.position = {0, 0, 0};
    ASSERT_EQ(xrCreateActionSpace(session_, &info, &left), XR_SUCCESS);
    info.action = aim;
    ASSERT_EQ(xrCreateActionSpace(session_, &info, &left_aim), XR_SUCCESS);
    ASSERT_NO_FATAL_FAILURE(begin());
    frame();
    EXPECT_EQ(locate(right, local_, times_[0]).locationFlags, 0u);  // not bound before the first sync
    frame();
    frame();
    ASSERT_EQ(sync(set), XR_SUCCESS);
    XrActionStateGetInfo get{XR_TYPE_ACTION_STATE_GET_INFO, nullptr, hand, right_()};
    auto pose = typed<XrActionStatePose>(XR_TYPE_ACTION_STATE_POSE);
    ASSERT_EQ(xrGetActionStatePose(session_, &get, &pose), XR_SUCCESS);
    EXPECT_TRUE(pose.isActive);
    const XrTime t = times_[2] + 5000000;  // 25 ms after t0
    EXPECT_EQ(t - times_[0], 25000000);
    const XrSpaceLocation at = locate(right, local_, t);
    EXPECT_EQ(at.locationFlags, kLocated);
    // (0.1, 1.2, -0.3) + 0.025 s * (0.5, 0, -0.25)
    expect_pose(at.pose, {0.1125, 1.2, -0.30625}, {0, 0.6, 0, 0.8}, "right grip");
    // q turns (0, 0, -0.1) by 2 atan(0.6 / 0.8) about y: cos = 0.28, sin = 0.96, so to (-0.096, 0, -0.028).
    const auto turned = rotated({0, 0.6f, 0, 0.8f}, {0, 0, -0.1});
    EXPECT_NEAR(turned[0], -0.096, 1e-6);
    EXPECT_NEAR(turned[2], -0.028, 1e-6);
    expect_pose(locate(offset, local_, t).pose, {0.1125 - 0.096, 1.2, -0.30625 - 0.028}, {0, 0.6, 0, 0.8}, "offset");
    // The grip in the offset space: the offset's inverse, (0, 0, 0.1).
    expect_pose(locate(right, offset, t).pose, {0, 0, 0.1}, {0, 0, 0, 1}, "grip in offset");
    EXPECT_EQ(locate(left, local_, t).locationFlags, 0u);  // `hand` has no left binding
    const XrSpaceLocation l = locate(left_aim, local_, t);
    EXPECT_EQ(l.locationFlags, kLocated);
    expect_pose(l.pose, {-0.2, -0.3, -0.4}, {0, 0, 0, 1}, "left aim, the default");
}

// STAGE's origin at (1, 0, 2) in LOCAL, turned 90 degrees about y: LOCAL, the head and a grip
// in STAGE are its inverse applied, R^T (p - (1, 0, 2)), with R^T taking (x, z) to (-z, x).
TEST_F(XrInputTest, TheStageOffsetAndItsInverse) {
    ASSERT_NO_FATAL_FAILURE(
        start("xr_input_stage", {{"stage_offset", {{"position", {1, 0, 2}}, {"orientation", {0, kHalf, 0, kHalf}}}}}));
    const XrSpace stage = reference_space(XR_REFERENCE_SPACE_TYPE_STAGE);
    const XrSpace view = reference_space(XR_REFERENCE_SPACE_TYPE_VIEW);
    const XrActionSet set = action_set();
    const XrAction hand = action(set, "hand", XR_ACTION_TYPE_POSE_INPUT);
    ASSERT_EQ(suggest(kSimple, {{hand, "/user/hand/right/input/grip/pose"}}), XR_SUCCESS);
    ASSERT_EQ(attach(set), XR_SUCCESS);
    XrActionSpaceCreateInfo info{
        XR_TYPE_ACTION_SPACE_CREATE_INFO, nullptr, hand, XR_NULL_PATH, {{0, 0, 0, 1}, {0, 0, 0}}};
    XrSpace grip = XR_NULL_HANDLE;
    ASSERT_EQ(xrCreateActionSpace(session_, &info, &grip), XR_SUCCESS);
    ASSERT_NO_FATAL_FAILURE(begin());
    const XrTime t = frame();
    ASSERT_EQ(sync(set), XR_SUCCESS);
    expect_pose(locate(stage, local_, t).pose, {1, 0, 2}, {0, kHalf, 0, kHalf}, "STAGE in LOCAL");
    expect_pose(locate(local_, stage, t).pose, {2, 0, -1}, {0, -kHalf, 0, kHalf}, "LOCAL in STAGE");
    // The head at (0, 1.6, 0): (0, 1.6, 0) - (1, 0, 2) = (-1, 1.6, -2), turned to (2, 1.6, -1).
    expect_pose(locate(view, stage, t).pose, {2, 1.6, -1}, {0, -kHalf, 0, kHalf}, "VIEW in STAGE");
    expect_pose(locate(stage, view, t).pose, {1, -1.6, 2}, {0, kHalf, 0, kHalf}, "STAGE in VIEW");
    // The right grip's default (0.2, -0.3, -0.4): (-0.8, -0.3, -2.4), turned to (2.4, -0.3, -0.8).
    expect_pose(locate(grip, stage, t).pose, {2.4, -0.3, -0.8}, {0, -kHalf, 0, kHalf}, "grip in STAGE");
    expect_pose(locate(grip, view, t).pose, {0.2, -1.9, -0.4}, {0, 0, 0, 1}, "grip in VIEW");
    // The eyes in STAGE: the head's x axis there is R^T (1, 0, 0) = (0, 0, 1), so the left eye
    // is 0.032 m (half the default IPD) before the head along z, the right one after.
    XrViewLocateInfo li{XR_TYPE_VIEW_LOCATE_INFO, nullptr, XR_VIEW_CONFIGURATION_TYPE_PRIMARY_STEREO, t, stage};
    auto vs = typed<XrViewState>(XR_TYPE_VIEW_STATE);
    XrView views[2] = {typed<XrView>(XR_TYPE_VIEW), typed<XrView>(XR_TYPE_VIEW)};
    std::uint32_t n = 0;
    ASSERT_EQ(xrLocateViews(session_, &li, &vs, 2, &n, views), XR_SUCCESS);
    expect_pose(views[0].pose, {2, 1.6, -1.032}, {0, -kHalf, 0, kHalf}, "left eye in STAGE");
    expect_pose(views[1].pose, {2, 1.6, -0.968}, {0, -kHalf, 0, kHalf}, "right eye in STAGE");
}

// The head moving at (0.1, 0, 0) m/s and yawing at 0.5 rad/s after its own pitch of 90 degrees
// about x: 0.2 s after t0 it is at (0.02, 1.6, 0); its x axis (unmoved by the pitch) is yawed
// 0.1 rad to (cos 0.1, 0, -sin 0.1), and its forward (-z, pitched up to +y) stays up.
TEST_F(XrInputTest, TheHeadMovesAndYaws) {
    ASSERT_NO_FATAL_FAILURE(
        start("xr_input_head", {{"head", {{"orientation", {kHalf, 0, 0, kHalf}}}},
                                {"head_motion", {{"velocity_m_s", {0.1, 0, 0}}, {"yaw_rate_rad_s", 0.5}}}}));
    const XrSpace view = reference_space(XR_REFERENCE_SPACE_TYPE_VIEW);
    ASSERT_NO_FATAL_FAILURE(begin());
    const XrTime t0 = frame();
    const XrTime t = t0 + 200000000;
    const XrSpaceLocation l = locate(view, local_, t);
    EXPECT_NEAR(l.pose.position.x, 0.02, 1e-6);
    EXPECT_NEAR(l.pose.position.y, 1.6, 1e-6);
    EXPECT_NEAR(l.pose.position.z, 0, 1e-6);
    const auto x = rotated(l.pose.orientation, {1, 0, 0});
    EXPECT_NEAR(x[0], std::cos(0.1), 1e-6);
    EXPECT_NEAR(x[1], 0, 1e-6);
    EXPECT_NEAR(x[2], -std::sin(0.1), 1e-6);
    const auto forward = rotated(l.pose.orientation, {0, 0, -1});
    EXPECT_NEAR(forward[0], 0, 1e-6);
    EXPECT_NEAR(forward[1], 1, 1e-6);
    EXPECT_NEAR(forward[2], 0, 1e-6);
    // The views follow: the left eye 0.032 m back along that x axis.
    XrViewLocateInfo li{XR_TYPE_VIEW_LOCATE_INFO, nullptr, XR_VIEW_CONFIGURATION_TYPE_PRIMARY_STEREO, t, local_};
    auto vs = typed<XrViewState>(XR_TYPE_VIEW_STATE);
    XrView views[2] = {typed<XrView>(XR_TYPE_VIEW), typed<XrView>(XR_TYPE_VIEW)};
    std::uint32_t n = 0;
    ASSERT_EQ(xrLocateViews(session_, &li, &vs, 2, &n, views), XR_SUCCESS);
    EXPECT_NEAR(views[0].pose.position.x, 0.02 - 0.032 * std::cos(0.1), 1e-6);
    EXPECT_NEAR(views[0].pose.position.z, 0.032 * std::sin(0.1), 1e-6);
    // At t0 it is where the file puts it.
    expect_pose(locate(view, local_, t0).pose, {0, 1.6, 0}, {kHalf, 0, 0, kHalf}, "head at t0");
}

// Each xrApplyHapticFeedback and xrStopHapticFeedback reaches the log as one line per bound
// output it drives; a non-vibration action or a foreign subaction path is refused.
TEST_F(XrInputTest, HapticsReachTheLog) {
    const std::string log = scratch_dir("xr_input_haptics_log") + "/haptics.jsonl";
    ASSERT_NO_FATAL_FAILURE(start("xr_input_haptics", {{"interaction_profile", kTouch}, {"haptics_log", log}}));
    const XrActionSet set = action_set();
    const XrAction buzz = action(set, "buzz", XR_ACTION_TYPE_VIBRATION_OUTPUT),
                   fire = action(set, "fire", XR_ACTION_TYPE_BOOLEAN_INPUT);
    ASSERT_EQ(suggest(kTouch, {{buzz, "/user/hand/left/output/haptic"},
                               {buzz, "/user/hand/right/output/haptic"},
                               {fire, "/user/hand/right/input/trigger"}}),
              XR_SUCCESS);
    ASSERT_EQ(attach(set), XR_SUCCESS);
    ASSERT_NO_FATAL_FAILURE(begin());
    frame();
    ASSERT_EQ(sync(set), XR_SUCCESS);
    frame();
    frame();
    XrHapticVibration v{XR_TYPE_HAPTIC_VIBRATION, nullptr, 20000000, 160.0f, 0.5f};
    XrHapticActionInfo info{XR_TYPE_HAPTIC_ACTION_INFO, nullptr, buzz, right_()};
    const auto* header = reinterpret_cast<const XrHapticBaseHeader*>(&v);
    ASSERT_EQ(xrApplyHapticFeedback(session_, &info, header), XR_SUCCESS);
    frame();
    info.subactionPath = XR_NULL_PATH;
    ASSERT_EQ(xrStopHapticFeedback(session_, &info), XR_SUCCESS);
    info.action = fire;
    EXPECT_EQ(xrApplyHapticFeedback(session_, &info, header), XR_ERROR_ACTION_TYPE_MISMATCH);
    info.action = buzz;
    info.subactionPath = path("/user/head");
    EXPECT_EQ(xrApplyHapticFeedback(session_, &info, header), XR_ERROR_PATH_UNSUPPORTED);

    const auto text = lines(file_text(log));
    ASSERT_EQ(text.size(), 3u) << file_text(log);
    const json apply = json::parse(text[0]), stop_left = json::parse(text[1]), stop_right = json::parse(text[2]);
    EXPECT_EQ(apply, (json{{"frame", 2},
                           {"subaction", "/user/hand/right"},
                           {"binding", "/user/hand/right/output/haptic"},
                           {"duration_ns", 20000000},
                           {"frequency", 160.0},
                           {"amplitude", 0.5}}));
    EXPECT_EQ(stop_left, (json{{"frame", 3}, {"subaction", "/user/hand/left"}, {"stop", true}}));
    EXPECT_EQ(stop_right, (json{{"frame", 3}, {"subaction", "/user/hand/right"}, {"stop", true}}));
}

// Before the session is focused xrSyncActions says XR_SESSION_NOT_FOCUSED and every action is
// inactive (11.5); once focused the same input reads. Unattached sets are refused.
TEST_F(XrInputTest, AnUnfocusedSyncLeavesActionsInactive) {
    ASSERT_NO_FATAL_FAILURE(start("xr_input_unfocused",
                                  {{"interaction_profile", kTouch},
                                   {"inputs", {{{"path", "/user/hand/right/input/trigger/value"}, {"value", 1.0}}}}}));
    const XrActionSet set = action_set(), other = action_set("menu");
    const XrAction fire = action(set, "fire", XR_ACTION_TYPE_BOOLEAN_INPUT),
                   elsewhere = action(other, "back", XR_ACTION_TYPE_BOOLEAN_INPUT);
    ASSERT_EQ(suggest(kTouch, {{fire, "/user/hand/right/input/trigger/value"}}), XR_SUCCESS);
    ASSERT_EQ(attach(set), XR_SUCCESS);
    EXPECT_EQ(sync(set), XR_SESSION_NOT_FOCUSED);  // READY, not running
    ASSERT_NO_FATAL_FAILURE(begin());
    EXPECT_EQ(sync(set), XR_SESSION_NOT_FOCUSED);  // running, not yet FOCUSED
    XrActionStateBoolean s = boolean(fire);
    EXPECT_FALSE(s.isActive);
    EXPECT_FALSE(s.currentState);
    EXPECT_FALSE(s.changedSinceLastSync);
    EXPECT_EQ(sync(other), XR_ERROR_ACTIONSET_NOT_ATTACHED);
    XrActionStateGetInfo info{XR_TYPE_ACTION_STATE_GET_INFO, nullptr, elsewhere, XR_NULL_PATH};
    EXPECT_EQ(xrGetActionStateBoolean(session_, &info, &s), XR_ERROR_ACTIONSET_NOT_ATTACHED);
    frame();  // now FOCUSED
    ASSERT_EQ(sync(set), XR_SUCCESS);
    s = boolean(fire);
    EXPECT_TRUE(s.isActive);
    EXPECT_TRUE(s.currentState);
    EXPECT_TRUE(s.changedSinceLastSync);
    // Syncing only the left hand's half of the set leaves the right's binding inactive.
    ASSERT_EQ(sync(set, left_()), XR_SUCCESS);
    EXPECT_FALSE(boolean(fire).isActive);
}

// An input the configured profile lacks is a configuration error: xrCreateInstance fails and
// says which path on stderr.
TEST_F(XrInputTest, AnInputTheProfileLacksFailsTheInstance) {
    dir_ = scratch_dir("xr_input_bad_config");
    use_xr_test_runtime(dir_, json{{"inputs", {{{"path", "/user/hand/right/input/trigger/value"}, {"value", 1}}}}});
    ::testing::internal::CaptureStderr();
    const XrResult r = create_instance();
    const std::string err = ::testing::internal::GetCapturedStderr();
    EXPECT_EQ(r, XR_ERROR_RUNTIME_FAILURE);
    EXPECT_NE(err.find("\"/user/hand/right/input/trigger/value\" is not a button or axis of "
                       "/interaction_profiles/khr/simple_controller"),
              std::string::npos)
        << err;
}

}  // namespace
}  // namespace vergence::test
