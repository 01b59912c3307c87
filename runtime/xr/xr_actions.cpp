#include "runtime/xr/xr_actions.h"

#include <cstring>
#include <string>
#include <vector>

#include "runtime/xr/xr_common.h"

namespace vergence::runtime::xr {

const std::array<const char*, 5>& suggested_profiles() {
    static const std::array<const char*, 5> profiles = {
        "/interaction_profiles/khr/simple_controller", "/interaction_profiles/oculus/touch_controller",
        "/interaction_profiles/valve/index_controller", "/interaction_profiles/htc/vive_controller",
        "/interaction_profiles/microsoft/motion_controller"};
    return profiles;
}

namespace {

enum Act { trigger, squeeze, a, b, menu, thumbstick, grip, aim, haptic, kActs };

struct ActionSpec {
    const char* name;
    const char* localized;
    XrActionType type;
};
constexpr ActionSpec kActions[kActs] = {
    {"trigger", "Trigger", XR_ACTION_TYPE_FLOAT_INPUT},
    {"squeeze", "Squeeze", XR_ACTION_TYPE_FLOAT_INPUT},
    {"a", "A button", XR_ACTION_TYPE_BOOLEAN_INPUT},
    {"b", "B button", XR_ACTION_TYPE_BOOLEAN_INPUT},
    {"menu", "Menu", XR_ACTION_TYPE_BOOLEAN_INPUT},
    {"thumbstick", "Thumbstick", XR_ACTION_TYPE_VECTOR2F_INPUT},
    {"grip_pose", "Grip pose", XR_ACTION_TYPE_POSE_INPUT},
    {"aim_pose", "Aim pose", XR_ACTION_TYPE_POSE_INPUT},
    {"haptic", "Haptic pulse", XR_ACTION_TYPE_VIBRATION_OUTPUT},
};

// A binding: the action and the component path under /user/hand/<side>/ (an empty side list
// means both hands). Component paths as the specification's interaction profiles list them
// (OpenXR 1.0, 6.4); an action that a controller lacks is left unbound on it.
struct Binding {
    Act act;
    const char* component;
    const char* sides = "lr";
};
struct Profile {
    const char* path;
    std::vector<Binding> bindings;
};

const std::vector<Profile>& profiles() {
    static const std::vector<Profile> p = {
        {suggested_profiles()[0],
         {{trigger, "input/select/click"},
          {menu, "input/menu/click"},
          {grip, "input/grip/pose"},
          {aim, "input/aim/pose"},
          {haptic, "output/haptic"}}},
        {suggested_profiles()[1],
         {{trigger, "input/trigger/value"},
          {squeeze, "input/squeeze/value"},
          {a, "input/x/click", "l"},
          {b, "input/y/click", "l"},
          {menu, "input/menu/click", "l"},
          {a, "input/a/click", "r"},
          {b, "input/b/click", "r"},
          {thumbstick, "input/thumbstick"},
          {grip, "input/grip/pose"},
          {aim, "input/aim/pose"},
          {haptic, "output/haptic"}}},
        {suggested_profiles()[2],
         {{trigger, "input/trigger/value"},
          {squeeze, "input/squeeze/value"},
          {a, "input/a/click"},
          {b, "input/b/click"},
          {thumbstick, "input/thumbstick"},
          {grip, "input/grip/pose"},
          {aim, "input/aim/pose"},
          {haptic, "output/haptic"}}},
        {suggested_profiles()[3],
         {{trigger, "input/trigger/value"},
          {squeeze, "input/squeeze/click"},
          {a, "input/trackpad/click"},
          {menu, "input/menu/click"},
          {thumbstick, "input/trackpad"},
          {grip, "input/grip/pose"},
          {aim, "input/aim/pose"},
          {haptic, "output/haptic"}}},
        {suggested_profiles()[4],
         {{trigger, "input/trigger/value"},
          {squeeze, "input/squeeze/click"},
          {a, "input/trackpad/click"},
          {menu, "input/menu/click"},
          {thumbstick, "input/thumbstick"},
          {grip, "input/grip/pose"},
          {aim, "input/aim/pose"},
          {haptic, "output/haptic"}}},
    };
    return p;
}

constexpr const char* kHandPaths[2] = {"/user/hand/left", "/user/hand/right"};

Located located(const XrSpaceLocation& l) {
    Located out;
    out.position = {l.pose.position.x, l.pose.position.y, l.pose.position.z};
    out.orientation =
        glm::dquat(l.pose.orientation.w, l.pose.orientation.x, l.pose.orientation.y, l.pose.orientation.z);
    out.position_valid = (l.locationFlags & XR_SPACE_LOCATION_POSITION_VALID_BIT) != 0;
    out.orientation_valid = (l.locationFlags & XR_SPACE_LOCATION_ORIENTATION_VALID_BIT) != 0;
    return out;
}

}  // namespace

struct Actions::Handles {
    XrInstance instance = XR_NULL_HANDLE;
    XrSession session = XR_NULL_HANDLE;
    XrSpace base = XR_NULL_HANDLE, view = XR_NULL_HANDLE;
    XrActionSet set = XR_NULL_HANDLE;
    XrAction actions[kActs] = {};
    XrPath hands[2] = {XR_NULL_PATH, XR_NULL_PATH};
    XrSpace grip_spaces[2] = {XR_NULL_HANDLE, XR_NULL_HANDLE}, aim_spaces[2] = {XR_NULL_HANDLE, XR_NULL_HANDLE};
    std::string profiles[2];

    ~Handles() {
        for (XrSpace s : {view, grip_spaces[0], grip_spaces[1], aim_spaces[0], aim_spaces[1]})
            if (s != XR_NULL_HANDLE) xrDestroySpace(s);
        if (set != XR_NULL_HANDLE) xrDestroyActionSet(set);  // its actions with it
    }

    Result<XrPath> path(const std::string& s) const {
        XrPath p = XR_NULL_PATH;
        if (XrResult r = xrStringToPath(instance, s.c_str(), &p); XR_FAILED(r))
            return xr_error(("xrStringToPath(" + s + ")").c_str(), r);
        return p;
    }

    Result<XrSpace> action_space(XrAction action, int hand) const {
        auto info = typed<XrActionSpaceCreateInfo>(XR_TYPE_ACTION_SPACE_CREATE_INFO);
        info.action = action;
        info.subactionPath = hands[hand];
        info.poseInActionSpace.orientation.w = 1;
        XrSpace s = XR_NULL_HANDLE;
        if (XrResult r = xrCreateActionSpace(session, &info, &s); XR_FAILED(r))
            return xr_error("xrCreateActionSpace", r);
        return s;
    }

    Located locate(XrSpace space, XrTime time) const {
        auto l = typed<XrSpaceLocation>(XR_TYPE_SPACE_LOCATION);
        if (XR_FAILED(xrLocateSpace(space, base, time, &l))) return {};
        return located(l);
    }

    template <class State>
    State state(Act act, int hand, XrStructureType type,
                XrResult (*get)(XrSession, const XrActionStateGetInfo*, State*)) const {
        auto info = typed<XrActionStateGetInfo>(XR_TYPE_ACTION_STATE_GET_INFO);
        info.action = actions[act];
        info.subactionPath = hands[hand];
        auto s = typed<State>(type);
        if (XR_FAILED(get(session, &info, &s))) s.isActive = XR_FALSE;
        return s;
    }
};

Actions::~Actions() = default;

Result<std::unique_ptr<Actions>> Actions::create(XrInstance instance, XrSession session, XrSpace base) {
    std::unique_ptr<Actions> a(new Actions());
    a->h_ = std::make_unique<Handles>();
    Handles& h = *a->h_;
    h.instance = instance;
    h.session = session;
    h.base = base;
    for (int i = 0; i < 2; ++i) {
        auto p = h.path(kHandPaths[i]);
        if (!p) return p.error();
        h.hands[i] = *p;
    }
    auto set_info = typed<XrActionSetCreateInfo>(XR_TYPE_ACTION_SET_CREATE_INFO);
    std::strcpy(set_info.actionSetName, "vergence");
    std::strcpy(set_info.localizedActionSetName, "Vergence");
    if (XrResult r = xrCreateActionSet(instance, &set_info, &h.set); XR_FAILED(r))
        return xr_error("xrCreateActionSet", r);
    for (int i = 0; i < kActs; ++i) {
        auto info = typed<XrActionCreateInfo>(XR_TYPE_ACTION_CREATE_INFO);
        std::strcpy(info.actionName, kActions[i].name);
        std::strcpy(info.localizedActionName, kActions[i].localized);
        info.actionType = kActions[i].type;
        info.countSubactionPaths = 2;
        info.subactionPaths = h.hands;
        if (XrResult r = xrCreateAction(h.set, &info, &h.actions[i]); XR_FAILED(r))
            return xr_error((std::string("xrCreateAction(") + kActions[i].name + ")").c_str(), r);
    }
    // A runtime that does not know a profile (an older one) refuses its suggestion: the
    // others still stand, so that is not an error unless none is taken.
    int taken = 0;
    std::string refused;
    for (const Profile& profile : profiles()) {
        std::vector<XrActionSuggestedBinding> suggested;
        for (const Binding& b : profile.bindings)
            for (int hand = 0; hand < 2; ++hand) {
                if (!std::strchr(b.sides, hand == 0 ? 'l' : 'r')) continue;
                auto p = h.path(std::string(kHandPaths[hand]) + "/" + b.component);
                if (!p) return p.error();
                suggested.push_back({h.actions[b.act], *p});
            }
        auto profile_path = h.path(profile.path);
        if (!profile_path) return profile_path.error();
        auto info = typed<XrInteractionProfileSuggestedBinding>(XR_TYPE_INTERACTION_PROFILE_SUGGESTED_BINDING);
        info.interactionProfile = *profile_path;
        info.countSuggestedBindings = static_cast<std::uint32_t>(suggested.size());
        info.suggestedBindings = suggested.data();
        if (XrResult r = xrSuggestInteractionProfileBindings(instance, &info); XR_FAILED(r))
            refused += std::string(refused.empty() ? "" : ", ") + profile.path + " (" + result_name(r) + ")";
        else ++taken;
    }
    if (taken == 0) return Error{"the OpenXR runtime took no controller bindings: " + refused};
    auto attach = typed<XrSessionActionSetsAttachInfo>(XR_TYPE_SESSION_ACTION_SETS_ATTACH_INFO);
    attach.countActionSets = 1;
    attach.actionSets = &h.set;
    if (XrResult r = xrAttachSessionActionSets(session, &attach); XR_FAILED(r))
        return xr_error("xrAttachSessionActionSets", r);
    for (int hand = 0; hand < 2; ++hand) {
        auto g = h.action_space(h.actions[grip], hand);
        if (!g) return g.error();
        h.grip_spaces[hand] = *g;
        auto m = h.action_space(h.actions[aim], hand);
        if (!m) return m.error();
        h.aim_spaces[hand] = *m;
    }
    auto view = typed<XrReferenceSpaceCreateInfo>(XR_TYPE_REFERENCE_SPACE_CREATE_INFO);
    view.referenceSpaceType = XR_REFERENCE_SPACE_TYPE_VIEW;
    view.poseInReferenceSpace.orientation.w = 1;
    if (XrResult r = xrCreateReferenceSpace(session, &view, &h.view); XR_FAILED(r))
        return xr_error("xrCreateReferenceSpace(VIEW)", r);
    return a;
}

Result<InputState> Actions::sync(XrTime time, bool focused) {
    Handles& h = *h_;
    InputState in;
    in.head = h.locate(h.view, time);
    if (profiles_stale_) {
        for (int hand = 0; hand < 2; ++hand) {
            auto p = typed<XrInteractionProfileState>(XR_TYPE_INTERACTION_PROFILE_STATE);
            h.profiles[hand].clear();
            if (XR_FAILED(xrGetCurrentInteractionProfile(h.session, h.hands[hand], &p)) ||
                p.interactionProfile == XR_NULL_PATH)
                continue;
            char text[XR_MAX_PATH_LENGTH] = {};
            std::uint32_t n = 0;
            if (XR_SUCCEEDED(xrPathToString(h.instance, p.interactionProfile, sizeof text, &n, text)))
                h.profiles[hand] = text;
        }
        profiles_stale_ = false;
    }
    if (!focused) return in;  // xrSyncActions would say XR_SESSION_NOT_FOCUSED: nothing is active
    XrActiveActionSet active{h.set, XR_NULL_PATH};  // a plain struct: no type, no chain
    auto sync = typed<XrActionsSyncInfo>(XR_TYPE_ACTIONS_SYNC_INFO);
    sync.countActiveActionSets = 1;
    sync.activeActionSets = &active;
    const XrResult r = xrSyncActions(h.session, &sync);
    if (XR_FAILED(r)) return xr_error("xrSyncActions", r);
    if (r == XR_SESSION_NOT_FOCUSED) return in;
    for (int hand = 0; hand < 2; ++hand) {
        HandInput& out = in.hands[hand];
        out.profile = h.profiles[hand];
        const auto pose = h.state<XrActionStatePose>(grip, hand, XR_TYPE_ACTION_STATE_POSE, xrGetActionStatePose);
        out.active = pose.isActive == XR_TRUE;
        if (!out.active) continue;
        out.grip = h.locate(h.grip_spaces[hand], time);
        out.aim = h.locate(h.aim_spaces[hand], time);
        auto value = [&](Act act) {
            const auto s = h.state<XrActionStateFloat>(act, hand, XR_TYPE_ACTION_STATE_FLOAT, xrGetActionStateFloat);
            return s.isActive ? s.currentState : 0.0f;
        };
        auto pressed = [&](Act act) {
            const auto s =
                h.state<XrActionStateBoolean>(act, hand, XR_TYPE_ACTION_STATE_BOOLEAN, xrGetActionStateBoolean);
            return s.isActive && s.currentState;
        };
        out.trigger = value(trigger);
        out.squeeze = value(squeeze);
        out.a = pressed(a);
        out.b = pressed(b);
        out.menu = pressed(menu);
        const auto stick =
            h.state<XrActionStateVector2f>(thumbstick, hand, XR_TYPE_ACTION_STATE_VECTOR2F, xrGetActionStateVector2f);
        if (stick.isActive) {
            out.thumb_x = stick.currentState.x;
            out.thumb_y = stick.currentState.y;
        }
    }
    return in;
}

Status Actions::pulse(Hand hand, std::int64_t duration_ns, float amplitude) {
    auto info = typed<XrHapticActionInfo>(XR_TYPE_HAPTIC_ACTION_INFO);
    info.action = h_->actions[haptic];
    info.subactionPath = h_->hands[static_cast<int>(hand)];
    auto vibration = typed<XrHapticVibration>(XR_TYPE_HAPTIC_VIBRATION);
    vibration.duration = duration_ns;
    vibration.frequency = XR_FREQUENCY_UNSPECIFIED;
    vibration.amplitude = amplitude;
    if (XrResult r = xrApplyHapticFeedback(h_->session, &info, reinterpret_cast<XrHapticBaseHeader*>(&vibration));
        XR_FAILED(r))
        return xr_error("xrApplyHapticFeedback", r);
    return {};
}

}  // namespace vergence::runtime::xr
