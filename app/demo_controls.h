// The demo's controls: what a controller asks of the demo, bound in the standard gamepad
// vocabulary (devices/gamepad.h) whatever pad it is: a switches the stereo output mode, x and
// y take the IPD down and up a millimetre, the left and right shoulders hold grab and
// translate and the left and right triggers rotate and zoom for the tracked hand, the left
// stick flies and the right stick's x turns the viewer; a wheel and pedals drive, a 3D
// mouse's navigation moves and turns. And what the demo sends back to a device's outputs (a
// CAN description's "from": the head pose, a wheel's centring torque).
#pragma once

#include <array>
#include <optional>

#include <glm/vec3.hpp>

#include "app/demo_devices.h"
#include "base/clock.h"
#include "devices/hub.h"
#include "devices/pose.h"
#include "interaction/pick_behaviors.h"

namespace vergence::app {

// What the controller's buttons asked for this frame: each on its press, once.
struct ControllerPresses {
    bool next_mode = false;  // the next stereo output mode
    bool ipd_down = false;  // IPD -1 mm
    bool ipd_up = false;  // IPD +1 mm
};

// The manipulation the hand holds on the controller, and from when (the latest arrival among
// the channels it is read from: the change takes effect from the fixed step at that time).
struct HeldManipulation {
    interaction::Manipulation held = interaction::Manipulation::none;
    Time since = 0;
};

// How the controller flies the viewer: a move in the tracking space's axes and a yaw rate,
// each 1 at full deflection.
struct FlyCommand {
    glm::dvec3 move{0.0};
    double yaw_rate = 0;
};

class ControllerMapping {
public:
    // The buttons pressed since the last call (a held button counts once).
    ControllerPresses presses(const devices::DeviceProxy& c);
    // The first held of grab (left shoulder), translate (right shoulder), rotate (left trigger)
    // and zoom (right trigger).
    static HeldManipulation held(const devices::DeviceProxy& c);
    // The fly command now; none when the controller is away or stale (a CAN bus gone quiet).
    static std::optional<FlyCommand> fly(const devices::DeviceProxy& c);

private:
    std::array<bool, 3> buttons_{};  // next mode, IPD down, IPD up as of the last call
};

// Feeds a CAN description's outputs ("from") each frame: the head pose, or a centring torque
// of 5 Nm per unit of steering for a force-feedback wheel. A failed write is said once.
class DeviceOutputs {
public:
    void feed(DemoDevices& devices, const devices::Pose& head);

private:
    bool warned_ = false;
};

}  // namespace vergence::app
