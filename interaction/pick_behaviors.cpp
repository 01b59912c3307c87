#include "interaction/pick_behaviors.h"

#include <cmath>

#include <glm/gtc/matrix_transform.hpp>

#include "interaction/pick_rays.h"

namespace vergence::interaction {
namespace {

runtime::Transform* writable_ancestor(const runtime::Node* n) {
    for (; n; n = n->parent())
        if (n->kind() == runtime::Node::Kind::transform) {
            auto* t = const_cast<runtime::Transform*>(static_cast<const runtime::Transform*>(n));
            if (t->writable()) return t;
        }
    return nullptr;
}

glm::dmat4 pose_matrix(const glm::dvec3& p, const glm::dquat& q) {
    return glm::translate(glm::dmat4(1.0), p) * glm::mat4_cast(q);
}

// The world matrix turned by `r` about the matrix's own origin.
glm::dmat4 turned(const glm::dmat4& world, const glm::dquat& r) {
    const glm::dvec3 o(world[3]);
    return glm::translate(glm::dmat4(1.0), o) * glm::mat4_cast(r) * glm::translate(glm::dmat4(1.0), -o) * world;
}

glm::dmat4 moved(const glm::dmat4& world, const glm::dvec3& d) { return glm::translate(glm::dmat4(1.0), d) * world; }

}  // namespace

std::string_view manipulation_name(Manipulation m) {
    switch (m) {
        case Manipulation::none: return "none";
        case Manipulation::rotate: return "rotate";
        case Manipulation::translate: return "translate";
        case Manipulation::zoom: return "zoom";
        case Manipulation::grab: return "grab";
    }
    return "none";
}

PickBehaviors::PickBehaviors(PickWorld& world, PickBehaviorOptions options) : world_(world), o_(options) {}

std::vector<ManipulationEvent> PickBehaviors::update(runtime::Scene& scene, const Pointer& p, std::int64_t step) {
    std::vector<ManipulationEvent> events;
    if (target_ && p.held != active_) {
        events.push_back({ManipulationEvent::Kind::drop, active_, target_->name(), shape_, step,
                          glm::dvec3(runtime::world_matrix(*target_)[3])});
        target_ = nullptr;
        active_ = Manipulation::none;
    }
    if (p.held != Manipulation::none && p.held != last_.held) {
        // A press: the nearest shape under the ray, if a writable transform places it (what
        // is in front of it blocks the pick, as in Java 3D).
        world_.sync(scene);
        const auto hits = pick_cone(world_, p.ray, o_.tolerance_rad, o_.pick);
        if (!hits.empty())
            if (runtime::Transform* t = writable_ancestor(hits.front().shape)) {
                target_ = t;
                active_ = p.held;
                shape_ = hits.front().node;
                anchor_ = hits.front().point;
                distance_ = hits.front().distance;
                press_direction_ = glm::normalize(p.ray.direction);
                grab_offset_ = glm::inverse(pose_matrix(p.position, p.orientation)) * runtime::world_matrix(*t);
                events.push_back({ManipulationEvent::Kind::pick, active_, t->name(), shape_, step, anchor_});
            }
    } else if (target_) {
        drag(p);
    }
    last_ = p;
    return events;
}

void PickBehaviors::drag(const Pointer& p) {
    const glm::dmat4 world = runtime::world_matrix(*target_);
    const glm::dvec3 dir = glm::normalize(p.ray.direction);
    const bool mouse = p.cursor && last_.cursor;
    const glm::dvec2 d = mouse ? *p.cursor - *last_.cursor : glm::dvec2(0.0);
    switch (active_) {
        case Manipulation::rotate:
            if (mouse) {
                if (d == glm::dvec2(0.0)) return;
                const glm::dquat r = glm::angleAxis(d.x * o_.rotate_factor, glm::normalize(p.screen_up)) *
                                     glm::angleAxis(d.y * o_.rotate_factor, glm::normalize(p.screen_right));
                move_to(turned(world, r));
            } else {
                move_to(turned(world, glm::normalize(p.orientation * glm::inverse(last_.orientation))));
            }
            break;
        case Manipulation::translate: {
            glm::dvec3 to = anchor_;
            if (mouse) {
                // The current ray through the drag plane (it faces the press ray).
                const double den = glm::dot(dir, press_direction_);
                if (std::abs(den) < 1e-9) return;
                const double t = glm::dot(anchor_ - p.ray.origin, press_direction_) / den;
                if (t <= 0) return;
                to = p.ray.origin + t * dir;
            } else {
                to = p.ray.origin + distance_ * dir;
            }
            move_to(moved(world, to - anchor_));
            anchor_ = to;
            break;
        }
        case Manipulation::zoom:
            if (mouse) {
                if (d.y == 0) return;
                move_to(moved(world, -press_direction_ * (d.y * o_.zoom_factor)));
            } else {
                const double push = glm::dot(p.position - last_.position, dir);
                if (push == 0) return;
                move_to(moved(world, dir * (o_.zoom_gain * push)));
            }
            break;
        case Manipulation::grab: move_to(pose_matrix(p.position, p.orientation) * grab_offset_); break;
        case Manipulation::none: break;
    }
}

void PickBehaviors::move_to(const glm::dmat4& world) {
    const glm::dmat4 parent = target_->parent() ? runtime::world_matrix(*target_->parent()) : glm::dmat4(1.0);
    target_->set_matrix(glm::inverse(parent) * world);
}

}  // namespace vergence::interaction
