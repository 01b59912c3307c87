// Java 3D's PickRotateBehavior, PickTranslateBehavior and PickZoomBehavior, and a grab, for
// one pointer: the mouse in a window (the ray from the centre eye through the cursor, and the
// cursor's motion in pixels) or a tracked controller (the ray along its pose). Pressing picks
// the nearest shape under the ray whose nearest writable transform (Transform::writable) the
// drag then moves, until release.
//
// Mouse (Java 3D's mapping and factors): rotate turns the object about its own origin,
// rotate_factor radians per pixel, horizontal motion about the screen's up axis and vertical
// about its right axis; translate keeps the picked point under the cursor on the plane
// through it facing the press ray; zoom moves it along the press ray, zoom_factor world units
// per pixel, toward the eye when dragged down.
// Controller: rotate turns the object by the controller's own turn; translate keeps the
// picked point on the ray at its press distance (a laser pointer); zoom moves it along the
// ray by zoom_gain times the controller's push along it; grab carries the object rigidly
// with the controller's pose.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <glm/gtc/quaternion.hpp>
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include "interaction/pick_world.h"
#include "runtime/scene/scene.h"

namespace vergence::interaction {

enum class Manipulation { none, rotate, translate, zoom, grab };
std::string_view manipulation_name(Manipulation m);

// A pointer as it is this step, in world coordinates.
struct Pointer {
    Ray ray;  // where it points
    glm::dvec3 position{0.0};  // the controller's position (mouse: the eye)
    glm::dquat orientation{1.0, 0.0, 0.0, 0.0};  // the controller's orientation
    std::optional<glm::dvec2> cursor;  // mouse: window pixels, y down; none: a controller
    glm::dvec3 screen_right{1, 0, 0}, screen_up{0, 1, 0};  // mouse: the screen's axes
    Manipulation held = Manipulation::none;  // the behaviour whose button is down
};

struct ManipulationEvent {
    enum class Kind { pick, drop } kind = Kind::pick;
    Manipulation manipulation = Manipulation::none;
    std::string node;  // the transform moved
    std::string shape;  // the shape picked
    std::int64_t step = 0;
    glm::dvec3 point{0.0};  // pick: the hit point; drop: the transform's world origin
};

struct PickBehaviorOptions {
    double rotate_factor = 0.03;  // radians per pixel (Java 3D's MouseRotate)
    double zoom_factor = 0.04;  // world units per pixel (Java 3D's MouseZoom)
    double zoom_gain = 4.0;  // controller: object travel per unit of push along the ray
    double tolerance_rad = 0;  // a press that misses tries a cone this wide (pick_cone)
    PickOptions pick;  // layers, faces; precision geometry
};

class PickBehaviors {
public:
    explicit PickBehaviors(PickWorld& world, PickBehaviorOptions options = {});

    // One fixed step: a press (held changes from none) picks, a drag moves, a release drops.
    // Changing the held behaviour mid-drag drops and picks again.
    std::vector<ManipulationEvent> update(runtime::Scene& scene, const Pointer& pointer, std::int64_t step);
    // The transform being moved, or null.
    const runtime::Transform* target() const { return target_; }
    void set_tolerance(double radians) { o_.tolerance_rad = radians; }
    Manipulation active() const { return active_; }

private:
    void drag(const Pointer& p);
    void move_to(const glm::dmat4& world);  // the target's new world matrix

    PickWorld& world_;
    PickBehaviorOptions o_;
    runtime::Transform* target_ = nullptr;
    Manipulation active_ = Manipulation::none;
    std::string shape_;
    Pointer last_;  // the pointer at the previous step
    double distance_ = 0;  // controller translate: the picked point's distance along the ray
    glm::dvec3 anchor_{0.0};  // translate: where the picked point is now
    glm::dvec3 press_direction_{0, 0, -1};  // mouse: the press ray (the drag plane's normal, zoom's axis)
    glm::dmat4 grab_offset_{1.0};  // grab: controller-from-target at the press
};

}  // namespace vergence::interaction
