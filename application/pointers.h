// A run's pointers and their behaviours: a tracked hand (its ray drawn, its manipulation
// held on the controller's bindings, AppContext::hold) and, in a window, the mouse (left rotates, right translates, middle
// zooms, as in Java 3D), each driving pick behaviours over one pick world; the pick and drop
// events they report, and what they moved.
#pragma once

#include <cstdint>
#include <deque>
#include <utility>
#include <vector>

#include <glm/vec3.hpp>

#include "application/stats_report.h"
#include "base/clock.h"
#include "devices/hub.h"
#include "interaction/pick_behaviors.h"
#include "interaction/pick_world.h"
#include "runtime/render/gl_context.h"
#include "runtime/scene/scene.h"
#include "runtime/view_platform.h"
#include "stereo/output_mode.h"
#include "stereo/rig.h"

namespace vergence::application {

// The manipulation the hand holds on the controller, and from when (the latest arrival among
// the channels it is read from: the change takes effect from the fixed step at that time).
struct HeldManipulation {
    interaction::Manipulation held = interaction::Manipulation::none;
    Time since = 0;
};

// The mouse over a window and what turns its cursor into a ray: the screen, the centre eye and
// the output mode of the last frame, and an eye image's pixels per radian (the pick tolerance).
struct MousePointer {
    runtime::MouseState state;
    const stereo::Screen& screen;
    glm::dvec3 centre_eye{0.0};  // tracking space
    stereo::OutputMode mode = stereo::OutputMode::anaglyph;
    double pixels_per_radian = 1000;
};

class Pointers {
public:
    Pointers() = default;
    Pointers(const Pointers&) = delete;
    Pointers& operator=(const Pointers&) = delete;

    // What the hand holds from now on (the controller's buttons as of this frame): applied
    // from the fixed step at its time, since the frame's steps may lie before it.
    void hold(const HeldManipulation& h);
    // This fixed step's pointers: the hand at time t, and the mouse when there is a window.
    void update(std::int64_t step, Time t, runtime::Scene& scene, const runtime::ViewPlatform& platform,
                const devices::DeviceProxy& hand, const MousePointer* mouse);

    // The world the pointers pick in; --collide slides the viewer along it too.
    interaction::PickWorld& world() { return pick_world_; }
    const std::vector<PickEventRecord>& pick_events() const { return pick_events_; }
    // Where the pick behaviours left what they moved (world matrices), in order of first move.
    std::vector<MovedNode> moved() const;

private:
    void update_hand(std::int64_t step, Time t, runtime::Scene& scene, const runtime::ViewPlatform& platform,
                     const devices::DeviceProxy& hand);
    void update_mouse(std::int64_t step, runtime::Scene& scene, const runtime::ViewPlatform& platform,
                      const MousePointer& mouse);
    void show_pointer(runtime::Scene& scene, const runtime::ViewPlatform& platform, const interaction::Pointer& p);
    void report(const char* pointer, const std::vector<interaction::ManipulationEvent>& events,
                const runtime::Transform* target);

    interaction::PickWorld pick_world_;
    interaction::PickBehaviors hand_behaviors_{pick_world_}, mouse_behaviors_{pick_world_};
    interaction::Manipulation hand_held_ = interaction::Manipulation::none;
    std::deque<std::pair<Time, interaction::Manipulation>> held_changes_;  // from when
    std::vector<PickEventRecord> pick_events_;
    std::vector<const runtime::Transform*> moved_;
    runtime::Transform* pointer_ = nullptr;  // the hand's ray, once a hand is seen
};

}  // namespace vergence::application
