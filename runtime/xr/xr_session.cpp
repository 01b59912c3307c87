#include "runtime/xr/xr_session.h"

#include <time.h>

#include <algorithm>
#include <cstdint>
#include <optional>
#include <vector>

#include <epoxy/egl.h>
#include <epoxy/gl.h>
#include <epoxy/glx.h>
// Xlib's macro for its return type would rename vergence::Status in what follows.
#undef Status

// openxr_platform.h declares the parts its includer asks for.
#define XR_USE_TIMESPEC
#define XR_USE_GRAPHICS_API_OPENGL
#define XR_USE_PLATFORM_EGL
#define XR_USE_PLATFORM_XLIB
#include <openxr/openxr.h>
#include <openxr/openxr_platform.h>
#include <openxr/openxr_reflection.h>

#include "runtime/xr/xr_actions.h"
#include "runtime/xr/xr_common.h"
#include "runtime/xr/xr_system.h"

namespace vergence::runtime::xr {

std::string session_state_name(int state) {
    switch (static_cast<XrSessionState>(state)) {
#define VERGENCE_XR_STATE(name, value) \
    case name: return enum_name(#name, "XR_SESSION_STATE_");
        // The reflection macro expands to the case labels, which clang-format cannot see.
        // clang-format off
        XR_LIST_ENUM_XrSessionState(VERGENCE_XR_STATE)
#undef VERGENCE_XR_STATE
        default: return "state_" + std::to_string(state);
        // clang-format on
    }
}

struct Session::Impl {
    Instance instance;
    std::string runtime, runtime_version;
    XrSystemId system = XR_NULL_SYSTEM_ID;
    XrSession session = XR_NULL_HANDLE;
    XrSpace local = XR_NULL_HANDLE;  // the base space: STAGE where offered, else LOCAL
    std::string base_space = "local";
    std::unique_ptr<Actions> actions;  // made after the base space, gone before it
    XrEnvironmentBlendMode blend = XR_ENVIRONMENT_BLEND_MODE_OPAQUE;
    PFN_xrConvertTimeToTimespecTimeKHR to_timespec = nullptr;
    XrSessionState state = XR_SESSION_STATE_UNKNOWN;
    bool running = false, over = false;
    std::vector<std::string> states;
    std::int64_t submitted = 0;
    std::uint32_t view_count = 0;
    struct Chain {
        XrSwapchain swapchain = XR_NULL_HANDLE;
        std::vector<std::uint32_t> textures;
        int width = 0, height = 0;
        std::uint32_t acquired = 0;
        bool released_this_frame = false;
    };
    std::vector<Chain> chains;
    std::vector<Chain> depth_chains;  // XR_KHR_composition_layer_depth: one per view, or none
    bool depth = false;  // the runtime offers the extension (and a depth format)

    ~Impl() {
        actions.reset();
        for (const auto* list : {&chains, &depth_chains})
            for (const Chain& c : *list)
                if (c.swapchain != XR_NULL_HANDLE) xrDestroySwapchain(c.swapchain);
        if (local != XR_NULL_HANDLE) xrDestroySpace(local);
        if (session != XR_NULL_HANDLE) xrDestroySession(session);
    }

    // A colour swapchain per view at its recommended size, sRGB: the runtime reads the bytes as
    // sRGB-encoded, which Vergence's composed frames are.
    Status make_swapchains(const std::vector<XrViewConfigurationView>& configs) {
        auto formats = enumerate<std::int64_t>("xrEnumerateSwapchainFormats",
                                               [this](std::uint32_t capacity, std::uint32_t* count, std::int64_t* f) {
                                                   return xrEnumerateSwapchainFormats(session, capacity, count, f);
                                               });
        if (!formats) return formats.error();
        if (std::find(formats->begin(), formats->end(), GL_SRGB8_ALPHA8) == formats->end())
            return Error{"the OpenXR runtime offers no GL_SRGB8_ALPHA8 swapchain, which Vergence's sRGB frames need"};
        // Depth in the eye targets' own format, so that it copies by a blit.
        depth = depth && std::find(formats->begin(), formats->end(), GL_DEPTH_COMPONENT24) != formats->end();
        for (const XrViewConfigurationView& v : configs) {
            if (Status s = make_chain(v, GL_SRGB8_ALPHA8, chains); !s) return s;
            if (depth)
                if (Status s = make_chain(v, GL_DEPTH_COMPONENT24, depth_chains); !s) return s;
        }
        return {};
    }

    // A swapchain of `format` at the view's recommended size, its GL textures enumerated.
    Status make_chain(const XrViewConfigurationView& v, std::int64_t format, std::vector<Chain>& into) {
        auto info = typed<XrSwapchainCreateInfo>(XR_TYPE_SWAPCHAIN_CREATE_INFO);
        info.usageFlags = format == GL_DEPTH_COMPONENT24
                              ? XR_SWAPCHAIN_USAGE_DEPTH_STENCIL_ATTACHMENT_BIT | XR_SWAPCHAIN_USAGE_TRANSFER_DST_BIT
                              : XR_SWAPCHAIN_USAGE_COLOR_ATTACHMENT_BIT | XR_SWAPCHAIN_USAGE_TRANSFER_DST_BIT;
        info.format = format;
        info.sampleCount = 1;
        info.width = v.recommendedImageRectWidth;
        info.height = v.recommendedImageRectHeight;
        info.faceCount = info.arraySize = info.mipCount = 1;
        Chain c;
        c.width = static_cast<int>(info.width);
        c.height = static_cast<int>(info.height);
        if (XrResult r = xrCreateSwapchain(session, &info, &c.swapchain); XR_FAILED(r))
            return xr_error("xrCreateSwapchain", r);
        into.push_back(c);
        Chain& made = into.back();
        auto images = enumerate(
            "xrEnumerateSwapchainImages",
            [&made](std::uint32_t capacity, std::uint32_t* count, XrSwapchainImageOpenGLKHR* gl) {
                return xrEnumerateSwapchainImages(made.swapchain, capacity, count,
                                                  reinterpret_cast<XrSwapchainImageBaseHeader*>(gl));
            },
            typed<XrSwapchainImageOpenGLKHR>(XR_TYPE_SWAPCHAIN_IMAGE_OPENGL_KHR));
        if (!images) return images.error();
        for (const auto& image : *images) made.textures.push_back(image.image);
        return {};
    }

    // Acquires and waits for a chain's next image; its texture.
    Result<unsigned> acquire(Chain& c) {
        auto acquire_info = typed<XrSwapchainImageAcquireInfo>(XR_TYPE_SWAPCHAIN_IMAGE_ACQUIRE_INFO);
        if (XrResult r = xrAcquireSwapchainImage(c.swapchain, &acquire_info, &c.acquired); XR_FAILED(r))
            return xr_error("xrAcquireSwapchainImage", r);
        auto wait = typed<XrSwapchainImageWaitInfo>(XR_TYPE_SWAPCHAIN_IMAGE_WAIT_INFO);
        wait.timeout = XR_INFINITE_DURATION;
        if (XrResult r = xrWaitSwapchainImage(c.swapchain, &wait); XR_FAILED(r))
            return xr_error("xrWaitSwapchainImage", r);
        if (c.acquired >= c.textures.size()) return Error{"the OpenXR runtime acquired an image it does not have"};
        return c.textures[c.acquired];
    }

    Status release(Chain& c) {
        auto release_info = typed<XrSwapchainImageReleaseInfo>(XR_TYPE_SWAPCHAIN_IMAGE_RELEASE_INFO);
        if (XrResult r = xrReleaseSwapchainImage(c.swapchain, &release_info); XR_FAILED(r))
            return xr_error("xrReleaseSwapchainImage", r);
        c.released_this_frame = true;
        return {};
    }

    void enter(XrSessionState s) {
        state = s;
        states.push_back(session_state_name(s));
    }
};

Session::Session(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
Session::~Session() = default;

namespace {

// The Xlib binding of a GLX window's context: its display, drawable and context, and the
// framebuffer configuration and visual the context was made with (as glXQueryContext says).
Result<XrGraphicsBindingOpenGLXlibKHR> xlib_binding(const GlContext::Glx& glx) {
    auto b = typed<XrGraphicsBindingOpenGLXlibKHR>(XR_TYPE_GRAPHICS_BINDING_OPENGL_XLIB_KHR);
    b.xDisplay = static_cast<Display*>(glx.display);
    b.glxDrawable = static_cast<GLXDrawable>(glx.drawable);
    b.glxContext = static_cast<GLXContext>(glx.context);
    int id = 0, screen = 0;
    if (glXQueryContext(b.xDisplay, b.glxContext, GLX_FBCONFIG_ID, &id) != Success ||
        glXQueryContext(b.xDisplay, b.glxContext, GLX_SCREEN, &screen) != Success)
        return Error{"an OpenXR session on a window needs its GLX context's configuration, which GLX did not give"};
    const int wanted[] = {GLX_FBCONFIG_ID, id, None};
    int n = 0;
    GLXFBConfig* configs = glXChooseFBConfig(b.xDisplay, screen, wanted, &n);
    if (!configs || n < 1) return Error{"the window's GLX framebuffer configuration is not found"};
    b.glxFBConfig = configs[0];
    int visual = 0;
    glXGetFBConfigAttrib(b.xDisplay, configs[0], GLX_VISUAL_ID, &visual);
    b.visualid = static_cast<std::uint32_t>(visual);
    XFree(configs);
    return b;
}

}  // namespace

Result<std::unique_ptr<Session>> Session::create(const std::string& application_name, const GlContext::Glx& glx) {
    auto impl = std::make_unique<Impl>();
    const bool window = glx.context != nullptr;
    std::vector<const char*> extensions = {"XR_KHR_opengl_enable", "XR_KHR_convert_timespec_time"};
    if (!window) extensions.push_back("XR_MNDX_egl_enable");  // the headless context's binding
    // Depth with the colour where the runtime takes it (reprojection uses it).
    if (auto offered = instance_extensions();
        offered && std::find(offered->begin(), offered->end(), "XR_KHR_composition_layer_depth") != offered->end()) {
        extensions.push_back("XR_KHR_composition_layer_depth");
        impl->depth = true;
    }
    auto instance = Instance::create(application_name, extensions);
    if (!instance) return instance.error();
    impl->instance = std::move(*instance);
    const XrInstance inst = impl->instance.get();
    auto props = typed<XrInstanceProperties>(XR_TYPE_INSTANCE_PROPERTIES);
    if (XrResult r = xrGetInstanceProperties(inst, &props); XR_FAILED(r)) return xr_error("xrGetInstanceProperties", r);
    impl->runtime = props.runtimeName;
    impl->runtime_version = xr_version_text(props.runtimeVersion);
    auto get = typed<XrSystemGetInfo>(XR_TYPE_SYSTEM_GET_INFO);
    get.formFactor = XR_FORM_FACTOR_HEAD_MOUNTED_DISPLAY;
    if (XrResult r = xrGetSystem(inst, &get, &impl->system); XR_FAILED(r)) return xr_error("xrGetSystem", r);

    // XR_KHR_opengl_enable: the requirements are asked for before the session (a runtime may
    // refuse the session otherwise); the context is OpenGL 3.3 core.
    PFN_xrGetOpenGLGraphicsRequirementsKHR requirements_fn = nullptr;
    if (Status s = impl->instance.function("xrGetOpenGLGraphicsRequirementsKHR", requirements_fn); !s) return s.error();
    auto req = typed<XrGraphicsRequirementsOpenGLKHR>(XR_TYPE_GRAPHICS_REQUIREMENTS_OPENGL_KHR);
    if (XrResult r = requirements_fn(inst, impl->system, &req); XR_FAILED(r))
        return xr_error("xrGetOpenGLGraphicsRequirementsKHR", r);
    if (XR_MAKE_VERSION(3, 3, 0) < req.minApiVersionSupported)
        return Error{"the OpenXR runtime needs OpenGL " + xr_version_text(req.minApiVersionSupported) +
                     " or newer; Vergence renders with OpenGL 3.3 core"};
    if (Status s = impl->instance.function("xrConvertTimeToTimespecTimeKHR", impl->to_timespec); !s) return s.error();

    // XR_MNDX_egl_enable: the headless context, current on this thread; or the window's.
    auto egl = typed<XrGraphicsBindingEGLMNDX>(XR_TYPE_GRAPHICS_BINDING_EGL_MNDX);
    auto create = typed<XrSessionCreateInfo>(XR_TYPE_SESSION_CREATE_INFO);
    std::optional<XrGraphicsBindingOpenGLXlibKHR> xlib;  // lives until the session is made
    if (window) {
        auto binding = xlib_binding(glx);
        if (!binding) return binding.error();
        xlib = *binding;
        create.next = &*xlib;
    } else {
        egl.getProcAddress = eglGetProcAddress;
        egl.display = eglGetCurrentDisplay();
        egl.context = eglGetCurrentContext();
        egl.config = EGL_NO_CONFIG_KHR;  // the context was made without one (EGL_KHR_no_config_context)
        if (egl.display == EGL_NO_DISPLAY || egl.context == EGL_NO_CONTEXT)
            return Error{"an OpenXR session needs Vergence's EGL context current on the calling thread"};
        create.next = &egl;
    }
    create.systemId = impl->system;
    if (XrResult r = xrCreateSession(inst, &create, &impl->session); XR_FAILED(r))
        return xr_error("xrCreateSession", r);

    // STAGE (the floor of a room-scale set-up) where the runtime has it, else LOCAL.
    const XrSession session = impl->session;
    auto spaces = enumerate<XrReferenceSpaceType>(
        "xrEnumerateReferenceSpaces", [session](std::uint32_t capacity, std::uint32_t* count, XrReferenceSpaceType* t) {
            return xrEnumerateReferenceSpaces(session, capacity, count, t);
        });
    if (!spaces) return spaces.error();
    const bool stage = std::find(spaces->begin(), spaces->end(), XR_REFERENCE_SPACE_TYPE_STAGE) != spaces->end();
    auto space = typed<XrReferenceSpaceCreateInfo>(XR_TYPE_REFERENCE_SPACE_CREATE_INFO);
    space.referenceSpaceType = stage ? XR_REFERENCE_SPACE_TYPE_STAGE : XR_REFERENCE_SPACE_TYPE_LOCAL;
    space.poseInReferenceSpace.orientation.w = 1;
    if (XrResult r = xrCreateReferenceSpace(impl->session, &space, &impl->local); XR_FAILED(r))
        return xr_error("xrCreateReferenceSpace", r);
    impl->base_space = stage ? "stage" : "local";
    auto actions = Actions::create(inst, impl->session, impl->local);
    if (!actions) return actions.error();
    impl->actions = std::move(*actions);

    const XrSystemId system = impl->system;
    auto modes = enumerate<XrEnvironmentBlendMode>(
        "xrEnumerateEnvironmentBlendModes",
        [&](std::uint32_t capacity, std::uint32_t* count, XrEnvironmentBlendMode* m) {
            return xrEnumerateEnvironmentBlendModes(inst, system, XR_VIEW_CONFIGURATION_TYPE_PRIMARY_STEREO, capacity,
                                                    count, m);
        });
    if (!modes) return modes.error();
    // Opaque where the runtime offers it (a headset that hides the world), else its first.
    if (modes->empty()) return Error{"the OpenXR runtime offers no environment blend mode"};
    impl->blend = std::find(modes->begin(), modes->end(), XR_ENVIRONMENT_BLEND_MODE_OPAQUE) != modes->end()
                      ? XR_ENVIRONMENT_BLEND_MODE_OPAQUE
                      : modes->front();
    auto configs = enumerate(
        "xrEnumerateViewConfigurationViews",
        [&](std::uint32_t capacity, std::uint32_t* count, XrViewConfigurationView* v) {
            return xrEnumerateViewConfigurationViews(inst, system, XR_VIEW_CONFIGURATION_TYPE_PRIMARY_STEREO, capacity,
                                                     count, v);
        },
        typed<XrViewConfigurationView>(XR_TYPE_VIEW_CONFIGURATION_VIEW));
    if (!configs) return configs.error();
    impl->view_count = static_cast<std::uint32_t>(configs->size());
    if (Status st = impl->make_swapchains(*configs); !st) return st.error();
    return std::unique_ptr<Session>(new Session(std::move(impl)));
}

Status Session::poll_events() {
    Impl& s = *impl_;
    while (!s.over) {
        auto event = typed<XrEventDataBuffer>(XR_TYPE_EVENT_DATA_BUFFER);
        const XrResult r = xrPollEvent(s.instance.get(), &event);
        if (r == XR_EVENT_UNAVAILABLE) break;
        if (XR_FAILED(r)) return xr_error("xrPollEvent", r);
        if (event.type == XR_TYPE_EVENT_DATA_INSTANCE_LOSS_PENDING) {
            s.over = true;
            s.running = false;
            break;
        }
        if (event.type == XR_TYPE_EVENT_DATA_INTERACTION_PROFILE_CHANGED) s.actions->profile_changed();
        if (event.type != XR_TYPE_EVENT_DATA_SESSION_STATE_CHANGED) continue;
        const auto& changed = *reinterpret_cast<const XrEventDataSessionStateChanged*>(&event);
        s.enter(changed.state);
        switch (changed.state) {
            case XR_SESSION_STATE_READY: {
                auto begin = typed<XrSessionBeginInfo>(XR_TYPE_SESSION_BEGIN_INFO);
                begin.primaryViewConfigurationType = XR_VIEW_CONFIGURATION_TYPE_PRIMARY_STEREO;
                if (XrResult b = xrBeginSession(s.session, &begin); XR_FAILED(b)) return xr_error("xrBeginSession", b);
                s.running = true;
                break;
            }
            case XR_SESSION_STATE_STOPPING:
                if (XrResult e = xrEndSession(s.session); XR_FAILED(e)) return xr_error("xrEndSession", e);
                s.running = false;
                break;
            case XR_SESSION_STATE_EXITING:
            case XR_SESSION_STATE_LOSS_PENDING:
                s.running = false;
                s.over = true;
                break;
            default: break;
        }
    }
    return {};
}

bool Session::running() const { return impl_->running; }
bool Session::over() const { return impl_->over; }

Result<Frame> Session::wait_frame() {
    Impl& s = *impl_;
    auto wait = typed<XrFrameWaitInfo>(XR_TYPE_FRAME_WAIT_INFO);
    auto state = typed<XrFrameState>(XR_TYPE_FRAME_STATE);
    if (XrResult r = xrWaitFrame(s.session, &wait, &state); XR_FAILED(r)) return xr_error("xrWaitFrame", r);
    Frame f;
    f.predicted_display_time = state.predictedDisplayTime;
    f.predicted_display_period = state.predictedDisplayPeriod;
    f.should_render = state.shouldRender == XR_TRUE;
    timespec ts{};
    if (XrResult r = s.to_timespec(s.instance.get(), state.predictedDisplayTime, &ts); XR_FAILED(r))
        return xr_error("xrConvertTimeToTimespecTimeKHR", r);
    f.display_time = static_cast<Time>(ts.tv_sec) * kNanosPerSecond + ts.tv_nsec;

    auto locate = typed<XrViewLocateInfo>(XR_TYPE_VIEW_LOCATE_INFO);
    locate.viewConfigurationType = XR_VIEW_CONFIGURATION_TYPE_PRIMARY_STEREO;
    locate.displayTime = state.predictedDisplayTime;
    locate.space = s.local;
    auto view_state = typed<XrViewState>(XR_TYPE_VIEW_STATE);
    std::vector<XrView> views(s.view_count, typed<XrView>(XR_TYPE_VIEW));
    std::uint32_t n = 0;
    if (XrResult r = xrLocateViews(s.session, &locate, &view_state, s.view_count, &n, views.data()); XR_FAILED(r))
        return xr_error("xrLocateViews", r);
    f.views_valid = (view_state.viewStateFlags & XR_VIEW_STATE_ORIENTATION_VALID_BIT) != 0;
    for (std::uint32_t i = 0; i < n; ++i) {
        const XrView& v = views[i];
        EyeView e;
        e.position = {v.pose.position.x, v.pose.position.y, v.pose.position.z};
        e.orientation =
            glm::dquat(v.pose.orientation.w, v.pose.orientation.x, v.pose.orientation.y, v.pose.orientation.z);
        e.angle_left = v.fov.angleLeft;
        e.angle_right = v.fov.angleRight;
        e.angle_up = v.fov.angleUp;
        e.angle_down = v.fov.angleDown;
        f.views.push_back(e);
    }
    return f;
}

Status Session::begin_frame() {
    for (auto& c : impl_->chains) c.released_this_frame = false;
    auto begin = typed<XrFrameBeginInfo>(XR_TYPE_FRAME_BEGIN_INFO);
    // XR_FRAME_DISCARDED is a success: the frame before this one was not ended.
    if (XrResult r = xrBeginFrame(impl_->session, &begin); XR_FAILED(r)) return xr_error("xrBeginFrame", r);
    return {};
}

std::size_t Session::view_count() const { return impl_->chains.size(); }

std::pair<int, int> Session::view_size(std::size_t view) const {
    if (view >= impl_->chains.size()) return {0, 0};
    return {impl_->chains[view].width, impl_->chains[view].height};
}

Result<Session::Image> Session::acquire(std::size_t view) {
    if (view >= impl_->chains.size()) return Error{"no view " + std::to_string(view)};
    Impl::Chain& c = impl_->chains[view];
    auto colour = impl_->acquire(c);
    if (!colour) return colour.error();
    Image image{*colour, 0, c.width, c.height};
    if (impl_->depth) {
        auto depth = impl_->acquire(impl_->depth_chains[view]);
        if (!depth) return depth.error();
        image.depth = *depth;
    }
    return image;
}

Status Session::release(std::size_t view) {
    if (view >= impl_->chains.size()) return Error{"no view " + std::to_string(view)};
    if (Status s = impl_->release(impl_->chains[view]); !s) return s;
    if (impl_->depth) return impl_->release(impl_->depth_chains[view]);
    return {};
}

Status Session::end_frame(const Frame& frame) {
    Impl& s = *impl_;
    auto end = typed<XrFrameEndInfo>(XR_TYPE_FRAME_END_INFO);
    end.displayTime = frame.predicted_display_time;
    end.environmentBlendMode = s.blend;
    // One projection layer when every view was drawn, with the poses and angles it was drawn
    // from; else no layer ("no content", what a frame that should not render submits).
    bool drawn = !s.chains.empty() && frame.views.size() == s.chains.size();
    for (const auto& c : s.chains) drawn = drawn && c.released_this_frame;
    std::vector<XrCompositionLayerProjectionView> views;
    std::vector<XrCompositionLayerDepthInfoKHR> depths(s.depth ? s.chains.size() : 0);
    auto layer = typed<XrCompositionLayerProjection>(XR_TYPE_COMPOSITION_LAYER_PROJECTION);
    const XrCompositionLayerBaseHeader* layers[] = {reinterpret_cast<const XrCompositionLayerBaseHeader*>(&layer)};
    if (drawn) {
        for (std::size_t i = 0; i < s.chains.size(); ++i) {
            const EyeView& e = frame.views[i];
            auto v = typed<XrCompositionLayerProjectionView>(XR_TYPE_COMPOSITION_LAYER_PROJECTION_VIEW);
            v.pose.position = {static_cast<float>(e.position.x), static_cast<float>(e.position.y),
                               static_cast<float>(e.position.z)};
            v.pose.orientation = {static_cast<float>(e.orientation.x), static_cast<float>(e.orientation.y),
                                  static_cast<float>(e.orientation.z), static_cast<float>(e.orientation.w)};
            v.fov = {static_cast<float>(e.angle_left), static_cast<float>(e.angle_right),
                     static_cast<float>(e.angle_up), static_cast<float>(e.angle_down)};
            v.subImage.swapchain = s.chains[i].swapchain;
            v.subImage.imageRect = {{0, 0}, {s.chains[i].width, s.chains[i].height}};
            if (s.depth && frame.near_z != frame.far_z) {
                // OpenGL's window depth: 0 at the near plane, 1 at the far one (a frame that
                // does not say its range has no depth layer).
                XrCompositionLayerDepthInfoKHR& d = depths[i];
                d = typed<XrCompositionLayerDepthInfoKHR>(XR_TYPE_COMPOSITION_LAYER_DEPTH_INFO_KHR);
                d.subImage.swapchain = s.depth_chains[i].swapchain;
                d.subImage.imageRect = v.subImage.imageRect;
                d.minDepth = 0;
                d.maxDepth = 1;
                d.nearZ = static_cast<float>(frame.near_z);
                d.farZ = static_cast<float>(frame.far_z);
                v.next = &d;
            }
            views.push_back(v);
        }
        layer.space = s.local;
        layer.viewCount = static_cast<std::uint32_t>(views.size());
        layer.views = views.data();
        end.layerCount = 1;
        end.layers = layers;
    }
    if (XrResult r = xrEndFrame(s.session, &end); XR_FAILED(r)) return xr_error("xrEndFrame", r);
    ++impl_->submitted;
    return {};
}

Result<InputState> Session::sync_input(const Frame& frame) {
    return impl_->actions->sync(frame.predicted_display_time, impl_->state == XR_SESSION_STATE_FOCUSED);
}

Status Session::pulse(Hand hand, std::int64_t duration_ns, float amplitude) {
    return impl_->actions->pulse(hand, duration_ns, amplitude);
}

const std::string& Session::base_space() const { return impl_->base_space; }

Status Session::request_exit() {
    if (!impl_->running) return {};
    if (XrResult r = xrRequestExitSession(impl_->session); XR_FAILED(r)) return xr_error("xrRequestExitSession", r);
    return {};
}

const std::vector<std::string>& Session::states() const { return impl_->states; }
std::int64_t Session::frames_submitted() const { return impl_->submitted; }
std::string Session::runtime_name() const { return impl_->runtime; }
std::string Session::runtime_version() const { return impl_->runtime_version; }

}  // namespace vergence::runtime::xr
