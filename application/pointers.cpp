#include "application/pointers.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>

#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/quaternion.hpp>

#include "devices/pose.h"
#include "interaction/pick_rays.h"
#include "runtime/scene/shapes.h"

namespace vergence::application {

void Pointers::hold(const HeldManipulation& h) {
    const interaction::Manipulation queued = held_changes_.empty() ? hand_held_ : held_changes_.back().second;
    if (h.held != queued) held_changes_.emplace_back(h.since, h.held);
}

void Pointers::update(std::int64_t step, Time t, runtime::Scene& scene, const runtime::ViewPlatform& platform,
                      const devices::DeviceProxy& hand, const MousePointer* mouse) {
    while (!held_changes_.empty() && held_changes_.front().first <= t) {
        hand_held_ = held_changes_.front().second;
        held_changes_.pop_front();
    }
    update_hand(step, t, scene, platform, hand);
    if (mouse) update_mouse(step, scene, platform, *mouse);
}

void Pointers::update_hand(std::int64_t step, Time t, runtime::Scene& scene, const runtime::ViewPlatform& platform,
                           const devices::DeviceProxy& hand) {
    const devices::PoseHistory* h = hand.connected() ? hand.poses() : nullptr;
    if (!h) return;
    const devices::PoseSample s = h->at(t);
    if (s.origin == devices::PoseOrigin::invalid || !(s.pose.validity & devices::kPositionValid)) return;
    const runtime::ViewPlatform& p = platform;
    interaction::Pointer ptr;
    ptr.position = glm::dvec3(p.world_from_tracking() * glm::dvec4(s.pose.position, 1.0));
    ptr.orientation = p.orientation * s.pose.orientation;
    ptr.ray = interaction::ray_from_pose(ptr.position, ptr.orientation);
    ptr.held = hand_held_;
    show_pointer(scene, platform, ptr);
    report("hand", hand_behaviors_.update(scene, ptr, step), hand_behaviors_.target());
}

void Pointers::update_mouse(std::int64_t step, runtime::Scene& scene, const runtime::ViewPlatform& platform,
                            const MousePointer& mouse) {
    const runtime::MouseState& m = mouse.state;
    if (m.window.width <= 0 || m.window.height <= 0) return;
    const runtime::ViewPlatform& p = platform;
    const stereo::Screen& sc = mouse.screen;
    interaction::Pointer ptr;
    ptr.cursor = glm::dvec2(m.x, m.y);
    ptr.ray =
        interaction::mouse_ray(sc, mouse.centre_eye, interaction::screen_point(mouse.mode, m.window, *ptr.cursor), p);
    ptr.position = ptr.ray.origin;
    ptr.orientation = p.orientation;
    ptr.screen_right = p.orientation * glm::normalize(sc.lower_right - sc.lower_left);
    ptr.screen_up = p.orientation * glm::normalize(sc.upper_left - sc.lower_left);
    using interaction::Manipulation;
    ptr.held = m.left     ? Manipulation::rotate
               : m.right  ? Manipulation::translate
               : m.middle ? Manipulation::zoom
                          : Manipulation::none;
    // Java 3D's PickCanvas tolerance: two pixels of the eye image around the cursor.
    mouse_behaviors_.set_tolerance(2 / mouse.pixels_per_radian);
    report("mouse", mouse_behaviors_.update(scene, ptr, step), mouse_behaviors_.target());
}

// The hand's ray, drawn: a thin unlit cylinder 0.5 m long from the hand along its -z, on no
// pick layer (so it is neither picked nor in the way).
void Pointers::show_pointer(runtime::Scene& scene, const runtime::ViewPlatform& platform,
                            const interaction::Pointer& p) {
    if (!pointer_) {
        const double scale = platform.world_units_per_metre, length = 0.5 * scale;
        pointer_ = scene.root().add(std::make_unique<runtime::Transform>("hand pointer"));
        auto* along = pointer_->add(std::make_unique<runtime::Transform>(
            "hand ray", glm::rotate(glm::translate(glm::dmat4(1.0), glm::dvec3(0, 0, -length / 2)), -M_PI / 2,
                                    glm::dvec3(1, 0, 0))));
        runtime::Material m;
        m.unlit = true;
        m.diffuse = {0.2f, 0.9f, 1.0f};
        auto mesh = std::make_shared<const runtime::Mesh>(runtime::make_cylinder(0.002 * scale, length, 8));
        along->add(std::make_unique<runtime::Shape>("hand ray", mesh, m))->set_layers(0);
    }
    pointer_->set_matrix(glm::translate(glm::dmat4(1.0), p.position) * glm::mat4_cast(p.orientation));
}

void Pointers::report(const char* pointer, const std::vector<interaction::ManipulationEvent>& events,
                      const runtime::Transform* target) {
    for (const auto& e : events) {
        const char* kind = e.kind == interaction::ManipulationEvent::Kind::pick ? "pick" : "drop";
        std::printf("%s %s: %s (%s) by the %s at step %lld, [%.4f, %.4f, %.4f]\n", kind,
                    std::string(interaction::manipulation_name(e.manipulation)).c_str(), e.node.c_str(),
                    e.shape.c_str(), pointer, static_cast<long long>(e.step), e.point.x, e.point.y, e.point.z);
        pick_events_.push_back({pointer, e});
    }
    if (target && std::find(moved_.begin(), moved_.end(), target) == moved_.end()) moved_.push_back(target);
}

std::vector<MovedNode> Pointers::moved() const {
    std::vector<MovedNode> out;
    for (const runtime::Transform* t : moved_) out.push_back({t->name(), runtime::world_matrix(*t)});
    return out;
}

}  // namespace vergence::application
