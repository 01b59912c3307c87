#include "runtime/effects/billboard.h"

#include <cmath>
#include <stdexcept>

#include <glm/geometric.hpp>
#include <glm/gtc/matrix_transform.hpp>

namespace vergence::runtime {

Billboard::Billboard(Transform* target, glm::dvec3 position, Mode mode, glm::dvec3 axis)
    : target_(target), position_(position), mode_(mode), axis_(glm::normalize(axis)) {
    if (!target_) throw std::invalid_argument("Billboard: null transform");
}

void Billboard::update_view(const Viewer& viewer) {
    // The eye and the viewer's up in the parent's coordinates.
    const glm::dmat4 parent = target_->parent() ? world_matrix(*target_->parent()) : glm::dmat4(1.0);
    const glm::dmat4 inv = glm::inverse(parent);
    const glm::dvec3 eye(inv * glm::dvec4(viewer.eye, 1.0));
    const glm::dvec3 to_eye = eye - position_;
    glm::dmat3 r(1.0);
    if (mode_ == Mode::rotate_about_axis) {
        // Turn about the axis so that +z, projected onto the plane across the axis, points
        // where the eye's direction projects.
        const glm::dvec3 v = to_eye - axis_ * glm::dot(to_eye, axis_);
        const glm::dvec3 z0 = glm::dvec3(0, 0, 1) - axis_ * axis_.z;
        if (glm::length(v) < 1e-12 || glm::length(z0) < 1e-12) return;
        const glm::dvec3 a = glm::normalize(z0), b = glm::normalize(v);
        const double angle = std::atan2(glm::dot(axis_, glm::cross(a, b)), glm::dot(a, b));
        r = glm::dmat3(glm::rotate(glm::dmat4(1.0), angle, axis_));
    } else {
        if (glm::length(to_eye) < 1e-12) return;
        const glm::dvec3 up(inv * glm::dvec4(viewer.up, 0.0));
        const glm::dvec3 z = glm::normalize(to_eye);
        glm::dvec3 x = glm::cross(up, z);
        if (glm::length(x) < 1e-12) x = glm::cross(glm::dvec3(0, 0, 1), z);  // looking along up
        x = glm::normalize(x);
        r = glm::dmat3(x, glm::cross(z, x), z);
    }
    double scale = 1;
    if (pixels_) {
        // Distance and size in world units: the parent's scale (its first column's length)
        // turns parent units into world units.
        const double parent_scale = glm::length(glm::dvec3(parent[0]));
        const double distance = glm::length(to_eye) * parent_scale;
        scale = *pixels_ * distance / viewer.pixels_per_radian / parent_scale;
    }
    glm::dmat4 m(r * scale);
    m[3] = glm::dvec4(position_, 1.0);
    target_->set_matrix(m);
}

}  // namespace vergence::runtime
