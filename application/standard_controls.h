// The demo's controls, for any application: one call in build() binds them, one in
// fixed_update() flies the viewer. In the standard gamepad vocabulary (devices/gamepad.h),
// whatever pad it is: a switches the stereo output mode, x and y take the IPD down and up a
// millimetre, the left and right shoulders hold grab and translate and the left and right
// triggers rotate and zoom for the tracked hand; the left stick flies and the right stick's x
// turns the viewer; a wheel and pedals drive, a 3D mouse's navigation moves and turns.
#pragma once

#include <optional>

#include <glm/vec3.hpp>

#include "application/application.h"
#include "devices/hub.h"

namespace vergence {

// How a controller flies the viewer: a move in the tracking space's axes and a yaw rate,
// each 1 at full deflection.
struct FlyCommand {
    glm::dvec3 move{0.0};
    double yaw_rate = 0;
};

class StandardControls {
public:
    // Binds the buttons and the hand's manipulations (AppContext::on_press, hold).
    static void bind(AppContext& app);
    // Flies the viewer dt_s seconds: 0.5 tracking metres a second and 45 degrees a second at
    // full deflection; with --collide (AppContext::viewer_collides) the viewer, a capsule
    // 0.25 m in radius and 1 m tall, slides along what it meets.
    static void fly(AppContext& app, double dt_s);
    // The fly command a controller gives now; none when it is away or stale (a CAN bus gone
    // quiet). The left stick flies (x strafes, y moves forward: stick up is negative), the
    // right stick's x turns; a wheel ("steering", "throttle", "brake") drives instead, and a
    // 3D mouse's "navigation" twist moves and turns directly.
    static std::optional<FlyCommand> fly_command(const devices::DeviceProxy& controller);
};

}  // namespace vergence
