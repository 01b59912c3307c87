// The behaviour interfaces a scene holds: fixed-step behaviours (interpolators, pick
// behaviours, the demo scenes' own) and view-dependent ones (billboards, level of detail,
// particle quads), as Java 3D's Behavior nodes. Implementations live with what they change
// (runtime/animation, runtime/effects, interaction/).
#pragma once

#include <glm/vec3.hpp>

#include "base/time.h"

namespace vergence::runtime {

class Behavior {
public:
    virtual ~Behavior() = default;
    // Brings the behaviour's targets to their state at time t (a fixed update).
    virtual void update(Time t) = 0;
};

// What view-dependent behaviours (billboards, level of detail, particle quads) are given once
// per frame, before the scene is collected: the centre eye, so both eyes see the same choice.
struct Viewer {
    glm::dvec3 eye{0.0};  // the centre eye, world
    glm::dvec3 right{1, 0, 0}, up{0, 1, 0};  // the centre view's axes, world, unit
    double pixels_per_radian = 1000;  // an eye image's pixels per radian of view, at its centre
};

class ViewBehavior {
public:
    virtual ~ViewBehavior() = default;
    virtual void update_view(const Viewer& viewer) = 0;
};

}  // namespace vergence::runtime
