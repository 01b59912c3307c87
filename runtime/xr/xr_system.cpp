#include "runtime/xr/xr_system.h"

#include <algorithm>

#include <openxr/openxr.h>
#include <openxr/openxr_reflection.h>

#include "runtime/xr/xr_common.h"

namespace vergence::runtime {
namespace {

std::string view_configuration_name(XrViewConfigurationType t) {
    // The reflection macro expands to the case labels, which clang-format cannot see.
    // clang-format off
    switch (t) {
#define VERGENCE_XR_VIEW(name, value) \
    case name: return xr::enum_name(#name, "XR_VIEW_CONFIGURATION_TYPE_");
        XR_LIST_ENUM_XrViewConfigurationType(VERGENCE_XR_VIEW)
#undef VERGENCE_XR_VIEW
        default: return "view_configuration_" + std::to_string(static_cast<int>(t));
    }
    // clang-format on
}

std::string blend_mode_name(XrEnvironmentBlendMode m) {
    // The reflection macro expands to the case labels, which clang-format cannot see.
    // clang-format off
    switch (m) {
#define VERGENCE_XR_BLEND(name, value) \
    case name: return xr::enum_name(#name, "XR_ENVIRONMENT_BLEND_MODE_");
        XR_LIST_ENUM_XrEnvironmentBlendMode(VERGENCE_XR_BLEND)
#undef VERGENCE_XR_BLEND
        default: return "blend_mode_" + std::to_string(static_cast<int>(m));
    }
    // clang-format on
}

}  // namespace

std::string xr_version_text(std::uint64_t v) {
    return std::to_string(XR_VERSION_MAJOR(v)) + "." + std::to_string(XR_VERSION_MINOR(v)) + "." +
           std::to_string(XR_VERSION_PATCH(v));
}

Result<XrSystemInfo> query_xr_system() {
    XrSystemInfo info;
    auto extensions = xr::instance_extensions();
    if (!extensions) return extensions.error();
    info.extensions = std::move(*extensions);
    auto created = xr::Instance::create("vergence xr-info", {});
    if (!created) return created.error();
    const xr::Instance instance = std::move(*created);
    auto props = xr::typed<XrInstanceProperties>(XR_TYPE_INSTANCE_PROPERTIES);
    if (XrResult r = xrGetInstanceProperties(instance.get(), &props); XR_FAILED(r))
        return xr::xr_error("xrGetInstanceProperties", r);
    info.runtime_name = props.runtimeName;
    info.runtime_version = xr_version_text(props.runtimeVersion);

    auto get = xr::typed<XrSystemGetInfo>(XR_TYPE_SYSTEM_GET_INFO);
    get.formFactor = XR_FORM_FACTOR_HEAD_MOUNTED_DISPLAY;
    XrSystemId system = XR_NULL_SYSTEM_ID;
    if (XrResult r = xrGetSystem(instance.get(), &get, &system); XR_FAILED(r)) return xr::xr_error("xrGetSystem", r);
    auto sp = xr::typed<XrSystemProperties>(XR_TYPE_SYSTEM_PROPERTIES);
    if (XrResult r = xrGetSystemProperties(instance.get(), system, &sp); XR_FAILED(r))
        return xr::xr_error("xrGetSystemProperties", r);
    info.system_name = sp.systemName;
    info.vendor_id = sp.vendorId;
    info.max_layers = sp.graphicsProperties.maxLayerCount;
    info.max_swapchain_width = sp.graphicsProperties.maxSwapchainImageWidth;
    info.max_swapchain_height = sp.graphicsProperties.maxSwapchainImageHeight;
    info.orientation_tracking = sp.trackingProperties.orientationTracking == XR_TRUE;
    info.position_tracking = sp.trackingProperties.positionTracking == XR_TRUE;

    const XrInstance inst = instance.get();
    auto types = xr::enumerate<XrViewConfigurationType>(
        "xrEnumerateViewConfigurations", [&](std::uint32_t capacity, std::uint32_t* count, XrViewConfigurationType* t) {
            return xrEnumerateViewConfigurations(inst, system, capacity, count, t);
        });
    if (!types) return types.error();
    if (types->empty()) return Error{"the OpenXR runtime offers no view configuration for its head-mounted display"};
    const XrViewConfigurationType type =
        std::find(types->begin(), types->end(), XR_VIEW_CONFIGURATION_TYPE_PRIMARY_STEREO) != types->end()
            ? XR_VIEW_CONFIGURATION_TYPE_PRIMARY_STEREO
            : types->front();
    info.view_configuration = view_configuration_name(type);

    auto views = xr::enumerate(
        "xrEnumerateViewConfigurationViews",
        [&](std::uint32_t capacity, std::uint32_t* count, XrViewConfigurationView* v) {
            return xrEnumerateViewConfigurationViews(inst, system, type, capacity, count, v);
        },
        xr::typed<XrViewConfigurationView>(XR_TYPE_VIEW_CONFIGURATION_VIEW));
    if (!views) return views.error();
    for (const auto& v : *views)
        info.views.push_back({v.recommendedImageRectWidth, v.recommendedImageRectHeight, v.maxImageRectWidth,
                              v.maxImageRectHeight, v.recommendedSwapchainSampleCount, v.maxSwapchainSampleCount});

    auto modes = xr::enumerate<XrEnvironmentBlendMode>(
        "xrEnumerateEnvironmentBlendModes",
        [&](std::uint32_t capacity, std::uint32_t* count, XrEnvironmentBlendMode* m) {
            return xrEnumerateEnvironmentBlendModes(inst, system, type, capacity, count, m);
        });
    if (!modes) return modes.error();
    for (XrEnvironmentBlendMode m : *modes) info.blend_modes.push_back(blend_mode_name(m));
    return info;
}

}  // namespace vergence::runtime
