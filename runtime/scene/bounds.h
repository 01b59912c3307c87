// Bounding volumes of the scene graph: an axis-aligned box and a sphere, kept together.
#pragma once

#include <glm/mat4x4.hpp>
#include <glm/vec3.hpp>

namespace vergence::runtime {

struct Aabb {
    glm::dvec3 min{1e300}, max{-1e300};  // empty until something is added

    bool empty() const { return min.x > max.x; }
    void add(const glm::dvec3& p);
    void add(const Aabb& b);
    glm::dvec3 centre() const { return (min + max) * 0.5; }
    glm::dvec3 size() const { return max - min; }
    // The box around this box's eight corners after `m`.
    Aabb transformed(const glm::dmat4& m) const;
};

struct BoundingSphere {
    glm::dvec3 centre{0.0};
    double radius = -1;  // negative: empty
    bool empty() const { return radius < 0; }
};

struct Bounds {
    Aabb box;
    BoundingSphere sphere;
    bool empty() const { return box.empty(); }
    void add(const Bounds& b);
};

// The sphere around a box (its circumscribed sphere).
BoundingSphere sphere_around(const Aabb& b);
// The smallest sphere containing both (Ritter-style merge; exact for two spheres).
BoundingSphere merge(const BoundingSphere& a, const BoundingSphere& b);
// Bounds of a box in local coordinates after the transform `m`: the box is re-fitted around
// the transformed corners, the sphere transformed with the largest axis scale of `m`.
Bounds transform_bounds(const Aabb& local, const BoundingSphere& local_sphere, const glm::dmat4& m);

}  // namespace vergence::runtime
