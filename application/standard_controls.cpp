#include "application/standard_controls.h"

#include <algorithm>

#include <glm/gtc/quaternion.hpp>

namespace vergence {

void StandardControls::bind(AppContext& app) {
    using devices::GamepadAxis;
    using devices::GamepadButton;
    using interaction::Manipulation;
    app.on_press(GamepadButton::a, [&app] { app.set_output_mode(stereo::next_output_mode(app.output_mode())); });
    app.on_press(GamepadButton::x, [&app] { app.set_ipd(std::max(0.0, app.ipd_m() - 0.001)); });
    app.on_press(GamepadButton::y, [&app] { app.set_ipd(std::min(0.1, app.ipd_m() + 0.001)); });
    app.hold(GamepadButton::leftshoulder, Manipulation::grab);
    app.hold(GamepadButton::rightshoulder, Manipulation::translate);
    app.hold(GamepadAxis::lefttrigger, Manipulation::rotate);
    app.hold(GamepadAxis::righttrigger, Manipulation::zoom);
}

std::optional<FlyCommand> StandardControls::fly_command(const devices::DeviceProxy& c) {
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

void StandardControls::fly(AppContext& app, double dt) {
    const std::optional<FlyCommand> f = fly_command(app.controller());
    if (!f) return;
    runtime::ViewPlatform& p = app.platform();
    const double speed = 0.5 * p.world_units_per_metre * dt;
    const glm::dvec3 delta = p.orientation * (f->move * speed);
    if (app.viewer_collides() && glm::length(delta) > 0) {
        // The capsule is around the tracking origin, in tracking metres.
        interaction::PickWorld& world = app.pick_world();
        world.sync(app.scene());
        p.origin = world.slide(p.origin, delta, 0.25 * p.world_units_per_metre, 0.5 * p.world_units_per_metre);
    } else {
        p.origin += delta;
    }
    const double turn = f->yaw_rate * glm::radians(45.0) * dt;
    if (turn != 0) p.orientation = glm::normalize(glm::angleAxis(turn, glm::dvec3(0, 1, 0)) * p.orientation);
}

}  // namespace vergence
