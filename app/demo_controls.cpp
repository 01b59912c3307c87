#include "app/demo_controls.h"

#include <cstdio>
#include <utility>

#include <glm/gtc/quaternion.hpp>

namespace vergence::app {

ControllerPresses ControllerMapping::presses(const devices::DeviceProxy& c) {
    // Generic gamepads number their buttons; Sony's and Xbox pads have names.
    const bool b1 = c.button("button 1") || c.button("cross") || c.button("a"),
               b2 = c.button("button 2") || c.button("square") || c.button("x"),
               b3 = c.button("button 3") || c.button("triangle") || c.button("y");
    const ControllerPresses p{b1 && !buttons_[0], b2 && !buttons_[1], b3 && !buttons_[2]};
    buttons_ = {b1, b2, b3};
    return p;
}

HeldManipulation ControllerMapping::held(const devices::DeviceProxy& c) {
    using interaction::Manipulation;
    static constexpr std::array<std::pair<const char*, Manipulation>, 10> kHandButtons{{
        {"button 5", Manipulation::grab},      {"l1", Manipulation::grab},      {"lb", Manipulation::grab},
        {"button 6", Manipulation::translate}, {"r1", Manipulation::translate}, {"rb", Manipulation::translate},
        {"button 7", Manipulation::rotate},    {"l2 button", Manipulation::rotate},
        {"button 8", Manipulation::zoom},      {"r2 button", Manipulation::zoom}}};
    HeldManipulation h;
    for (const auto& [name, m] : kHandButtons) {
        const auto s = c.last(name);
        if (!s || s->kind != devices::ChannelKind::button) continue;
        h.since = std::max(h.since, s->arrival);
        if (s->value != 0 && h.held == Manipulation::none) h.held = m;
    }
    return h;
}

// Controller axes fly the viewer: x strafes, y moves forward (stick up is negative), rz (a
// Sony pad's right stick) turns; a wheel and pedals drive instead, and a 3D mouse's
// navigation twist moves and turns directly.
std::optional<FlyCommand> ControllerMapping::fly(const devices::DeviceProxy& c) {
    if (!c.connected()) return std::nullopt;
    auto axis = [&](const char* a, const char* b) { return c.axis(a).value_or(c.axis(b).value_or(0)); };
    // A device whose messages stopped (a CAN bus gone quiet) steers nothing.
    if (c.status().rfind("stale", 0) == 0) return std::nullopt;
    FlyCommand f;
    f.move = {axis("x", "left x"), 0, axis("y", "left y")};
    f.yaw_rate = -axis("rz", "right x");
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
