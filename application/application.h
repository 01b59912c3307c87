// A Vergence application: a scene and its behaviours, written once, run on every display and
// device Vergence has (Java 3D's and Vrui's promise). The application builds its scene graph,
// binds inputs by device role and in the standard gamepad vocabulary (devices/gamepad.h),
// and hands itself to vergence::run, which parses the demo's options (stereo mode, tracker,
// controller, hand, CAN device, size, frames, headless or window, clock, out) and the record
// and replay commands, and drives the frame loop with them:
//
//     class Hello : public vergence::Application {
//         std::string name() const override { return "hello"; }
//         vergence::Status build(vergence::AppContext& app) override {
//             app.scene().root().add(...);               // the scene graph
//             app.on_press(vergence::devices::GamepadButton::a, [&app] { ... });
//             return {};
//         }
//     };
//     int main(int argc, char** argv) { Hello hello; return vergence::run(hello, argc, argv); }
//
// docs/API.md is the tour; examples/hello the program.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <string_view>

#include "base/result.h"
#include "base/time.h"
#include "devices/gamepad.h"
#include "devices/hub.h"
#include "interaction/pick_behaviors.h"
#include "interaction/pick_world.h"
#include "runtime/scene/scene.h"
#include "runtime/view_platform.h"
#include "stereo/output_mode.h"

namespace CLI {
class App;
}  // namespace CLI

namespace vergence {

// A fixed update: step number `step` (from 1), at scene time `t` (nanoseconds from the run's
// start), dt_s seconds after the previous one (1 / --update-rate).
struct StepTime {
    std::int64_t step = 0;
    Time t = 0;
    double dt_s = 0;
};

// A frame: its number (from 0) and the scene time it is predicted to be seen at.
struct FrameTime {
    std::int64_t index = 0;
    Time display_time = 0;
};

// What the run gives an application: its scene, the viewer, the devices and the stereo
// output. Valid from build() to the end of the run.
class AppContext {
public:
    virtual ~AppContext() = default;

    // The scene graph the run renders: an empty one (black background, ambient light 0.2, no
    // other light) until the application fills it or hands over its own with set_scene (in
    // build() only: the renderer prepares the scene's meshes after build).
    // set_scene destroys the scene it replaces: references into it dangle from then on.
    virtual runtime::Scene& scene() = 0;
    virtual void set_scene(std::unique_ptr<runtime::Scene> scene) = 0;
    // Where tracking space sits in the world: its origin, orientation and world units per
    // tracking metre (runtime/view_platform.h). Moving it flies the viewer.
    virtual runtime::ViewPlatform& platform() = 0;

    // The devices by role, whatever the command line plugged in: the head (--tracker), the
    // tracked hand (--hand) and the controller (--controller, or a CAN device's --can); with
    // --xr the headset, its right controller's aim pose and its right controller's buttons. A
    // proxy is always there: disconnected when no device has that role or while it is away,
    // keeping its last state, and bound again when it returns.
    virtual const devices::DeviceProxy& head() const = 0;
    virtual const devices::DeviceProxy& hand() const = 0;
    virtual const devices::DeviceProxy& controller() const = 0;

    // Bindings on the controller, in the standard gamepad vocabulary; checked when each
    // frame's slot opens, after the devices are drained, in the order they were made.
    // `action` runs once each time `button` goes down.
    virtual void on_press(devices::GamepadButton button, std::function<void()> action) = 0;
    // While `button` is held (or `trigger` is past half way) the tracked hand's ray performs
    // `manipulation` on what it points at: Java 3D's pick-rotate, -translate and -zoom, or a
    // grab. The first binding held wins. The mouse in a window always has left rotate, right
    // translate, middle zoom. Only shapes under a writable transform (Transform::
    // set_writable) move, and only shapes on a pick layer (Shape::set_layers) are hit.
    virtual void hold(devices::GamepadButton button, interaction::Manipulation manipulation) = 0;
    virtual void hold(devices::GamepadAxis trigger, interaction::Manipulation manipulation) = 0;

    // The stereo output: the mode the next frame is composed in, and the eye separation.
    // quad_buffer needs the stereo window it was started in (--stereo quad-buffer): asked for
    // in any other run it is ignored. A headset shows each eye its own image (--xr): the mode
    // stays side-by-side, how its frames are kept.
    virtual stereo::OutputMode output_mode() const = 0;
    virtual void set_output_mode(stereo::OutputMode mode) = 0;
    virtual double ipd_m() const = 0;
    virtual void set_ipd(double ipd_m) = 0;  // clamped to 0 .. 0.2 m

    // The world the pointers pick in (Bullet, behind interaction/pick_world.h); sync() it with
    // the scene before asking it something yourself.
    virtual interaction::PickWorld& pick_world() = 0;
    // Whether the viewer should collide with the scene when flying (--collide).
    virtual bool viewer_collides() const = 0;

    // A haptic pulse, `seconds` long at `amplitude` (0..1), on the device with that role: a
    // headset's controllers ("right" or "hand", the one hand() is; "left"; --xr). Nothing
    // happens where the device has no haptics or is not there.
    virtual void pulse(std::string_view role, double seconds, double amplitude) = 0;

    // Ends the run after the current frame, as its last frame would.
    virtual void quit() = 0;
};

class Application {
public:
    virtual ~Application() = default;
    // The application's name, one word (no spaces or '/'): the window's title, the default
    // output folder (vergence-out/<name>), the first word of the command its recordings keep,
    // and how its errors and warnings start ("<name>: error: ...").
    virtual std::string name() const = 0;
    // Flags of its own, beside the run's (CLI11, <CLI/CLI.hpp>): bound to the application's
    // members, parsed before build(), recorded in its sessions and parsed again by replay.
    // check_options() then says whether they fit (an error: one line, exit status 2).
    virtual void add_options(CLI::App&) {}
    virtual Status check_options() { return {}; }
    // Builds the scene and binds the inputs, once, before the first frame (the devices are
    // open, the window not yet). An error ends the run before it starts, its message printed.
    virtual Status build(AppContext& app) = 0;
    // Each fixed update, after the pick behaviours and the scene's own behaviours
    // (runtime/scene/behavior.h) have run: the application's own step.
    virtual void fixed_update(AppContext&, const StepTime&) {}
    // Each frame, before the head pose is latched and the eyes are drawn.
    virtual void frame(AppContext&, const FrameTime&) {}
};

// Runs `app` with its command line, the exit status for main() (0; 1 a replay check failed;
// 2 bad input, said in one line on stderr; an exception out of the application's hooks is
// said the same way, the run's outputs taken back as for any failed run):
//   PROGRAM [options]                                     run (the demo's options and the
//                                                         application's: PROGRAM --help)
//   PROGRAM record --out DIR [--duration S] [--] [options]  run, recording every device's stream
//   PROGRAM replay DIR [--check FILE] [--write-expected FILE] [--speed X | --max-speed] [options]
//                                                         run again from a recorded session
// It sets the process up as the vergence executable does: glibc's mmap and trim thresholds at
// 1 GiB (frame-sized buffers are reused, not mapped afresh) and Mesa's GL thread on
// (mesa_glthread=true, MESA_DEBUG=silent) unless the environment sets mesa_glthread.
int run(Application& app, int argc, char** argv);

}  // namespace vergence
