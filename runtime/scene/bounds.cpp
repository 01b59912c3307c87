#include "runtime/scene/bounds.h"

#include <algorithm>
#include <cmath>

#include <glm/geometric.hpp>

namespace vergence::runtime {

void Aabb::add(const glm::dvec3& p) {
    min = glm::min(min, p);
    max = glm::max(max, p);
}

void Aabb::add(const Aabb& b) {
    if (b.empty()) return;
    add(b.min);
    add(b.max);
}

Aabb Aabb::transformed(const glm::dmat4& m) const {
    Aabb out;
    if (empty()) return out;
    for (int i = 0; i < 8; ++i) {
        const glm::dvec3 c{(i & 1) ? max.x : min.x, (i & 2) ? max.y : min.y, (i & 4) ? max.z : min.z};
        out.add(glm::dvec3(m * glm::dvec4(c, 1.0)));
    }
    return out;
}

BoundingSphere sphere_around(const Aabb& b) {
    if (b.empty()) return {};
    return {b.centre(), glm::length(b.size()) * 0.5};
}

BoundingSphere merge(const BoundingSphere& a, const BoundingSphere& b) {
    if (a.empty()) return b;
    if (b.empty()) return a;
    const glm::dvec3 d = b.centre - a.centre;
    const double dist = glm::length(d);
    if (dist + b.radius <= a.radius) return a;
    if (dist + a.radius <= b.radius) return b;
    const double r = (dist + a.radius + b.radius) * 0.5;
    return {a.centre + d * ((r - a.radius) / dist), r};
}

void Bounds::add(const Bounds& b) {
    box.add(b.box);
    sphere = merge(sphere, b.sphere);
}

Bounds transform_bounds(const Aabb& local, const BoundingSphere& local_sphere, const glm::dmat4& m) {
    Bounds out;
    out.box = local.transformed(m);
    if (!local_sphere.empty()) {
        const double sx = glm::length(glm::dvec3(m[0])), sy = glm::length(glm::dvec3(m[1])),
                     sz = glm::length(glm::dvec3(m[2]));
        out.sphere = {glm::dvec3(m * glm::dvec4(local_sphere.centre, 1.0)),
                      local_sphere.radius * std::max({sx, sy, sz})};
    }
    return out;
}

}  // namespace vergence::runtime
