#include "app/demo_controls.h"

#include <algorithm>
#include <cstdio>
#include <iterator>
#include <utility>

#include <glm/gtc/quaternion.hpp>

namespace vergence::app {

ControllerPresses ControllerMapping::presses(const devices::DeviceProxy& c) {
    using devices::GamepadButton;
    const bool a = c.pressed(GamepadButton::a), x = c.pressed(GamepadButton::x), y = c.pressed(GamepadButton::y);
    const ControllerPresses p{a && !buttons_[0], x && !buttons_[1], y && !buttons_[2]};
    buttons_ = {a, x, y};
    return p;
}

// A trigger holds its manipulation past half way (a generic pad's trigger button is 0 or 1).
HeldManipulation ControllerMapping::held(const devices::DeviceProxy& c) {
    using devices::GamepadAxis;
    using devices::GamepadButton;
    using interaction::Manipulation;
    const std::pair<std::optional<devices::Sample>, bool> controls[] = {
        {c.last(GamepadButton::leftshoulder), c.pressed(GamepadButton::leftshoulder)},
        {c.last(GamepadButton::rightshoulder), c.pressed(GamepadButton::rightshoulder)},
        {c.last(GamepadAxis::lefttrigger), c.value(GamepadAxis::lefttrigger) > 0.5},
        {c.last(GamepadAxis::righttrigger), c.value(GamepadAxis::righttrigger) > 0.5}};
    constexpr Manipulation kHeld[] = {Manipulation::grab, Manipulation::translate, Manipulation::rotate,
                                      Manipulation::zoom};
    HeldManipulation h;
    for (std::size_t i = 0; i < std::size(controls); ++i) {
        const auto& [last, held] = controls[i];
        if (!last) continue;
        h.since = std::max(h.since, last->arrival);
        if (held && h.held == Manipulation::none) h.held = kHeld[i];
    }
    return h;
}

// The left stick flies the viewer (x strafes, y moves forward: stick up is negative), the
// right stick's x turns; a wheel and pedals drive instead, and a 3D mouse's navigation twist
// moves and turns directly.
std::optional<FlyCommand> ControllerMapping::fly(const devices::DeviceProxy& c) {
    if (!c.connected()) return std::nullopt;
    // A device whose messages stopped (a CAN bus gone quiet) steers nothing.
    if (c.status().rfind("stale", 0) == 0) return std::nullopt;
    FlyCommand f;
    using devices::GamepadAxis;
    f.move = {c.value(GamepadAxis::leftx), 0, c.value(GamepadAxis::lefty)};
    f.yaw_rate = -c.value(GamepadAxis::rightx);
    if (const auto steering = c.axis("steering")) {
        // A wheel and pedals: the wheel turns the view (right is clockwise from above),
        // the throttle drives forward and the brake backs off.
        f.yaw_rate = -*steering;
        f.move = {0, 0, -(c.axis("throttle").value_or(0) - c.axis("brake").value_or(0))};
    }
    if (const auto nav = c.last("navigation")) {
        f.move = nav->pose.linear_velocity;
        f.yaw_rate = nav->pose.angular_velocity.y;
    }
    return f;
}

void DeviceOutputs::feed(DemoDevices& devices, const devices::Pose& head) {
    const devices::DeviceProxy& c = *devices.controller;
    if (devices.can_outputs.empty() || !c.connected()) return;
    const glm::dvec3 e = glm::eulerAngles(head.orientation);  // pitch (x), yaw (y), roll (z)
    for (const auto& out : devices.can_outputs) {
        std::optional<double> v;
        if (out.from == "steering.centering") v = -5.0 * c.axis("steering").value_or(0);
        else if (out.from == "head.position.x") v = head.position.x;
        else if (out.from == "head.position.y") v = head.position.y;
        else if (out.from == "head.position.z") v = head.position.z;
        else if (out.from == "head.pitch") v = glm::degrees(e.x);
        else if (out.from == "head.yaw") v = glm::degrees(e.y);
        else if (out.from == "head.roll") v = glm::degrees(-e.z);
        if (!v) continue;
        if (Status st = devices.hub->set_output(c.handle(), out.name, *v); !st && !warned_) {
            std::fprintf(stderr, "vergence: %s\n", st.error().message.c_str());
            warned_ = true;
        }
    }
}

}  // namespace vergence::app
