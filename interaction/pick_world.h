// Picking (Java 3D's PickTool and PickCanvas, three.js's Raycaster): a Bullet collision world
// that mirrors the scene's visible shapes as triangle-mesh BVHs, and rays cast into it.
// The mirror follows the scene (shapes added, removed, moved, switched off) on each sync;
// deforming shapes (skinned, morphed) are picked against their current vertices, their BVH
// refitted when a pick needs it. Hits say which shape, where, the face normal, the distance
// and the triangle (in the mesh's, and so glTF's, order). A single-sided material is not hit
// from behind unless asked.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <glm/gtc/quaternion.hpp>
#include <glm/vec3.hpp>

#include "runtime/scene/scene.h"

namespace vergence::interaction {

struct Ray {
    glm::dvec3 origin{0.0};
    glm::dvec3 direction{0, 0, -1};  // normalized on use
};

struct PickHit {
    const runtime::Shape* shape = nullptr;
    std::string node;  // the shape's name
    double distance = 0;  // along the ray (world units)
    glm::dvec3 point{0.0};  // world
    glm::dvec3 normal{0.0};  // the face's geometric normal, world, unit (bounds: the sphere's)
    int triangle = -1;  // in the mesh's triangle order; -1 when picked by bounds
    bool back_face = false;  // the ray met the face from behind
};

struct PickOptions {
    enum class Precision { geometry, bounds } precision = Precision::geometry;
    bool all = false;  // every hit, nearest first; otherwise the nearest only
    bool both_sides = false;  // hit single-sided faces from behind too
    std::uint32_t layers = ~0u;  // shapes on none of these layers are not pickable
    double max_distance = 1e7;
};

class PickWorld {
public:
    PickWorld();
    ~PickWorld();
    PickWorld(const PickWorld&) = delete;
    PickWorld& operator=(const PickWorld&) = delete;

    // Brings the mirror up to date with the scene's visible shapes and their transforms.
    // Shapes on no layer (mask 0: particles, labels, a pointer) are left out.
    void sync(runtime::Scene& scene);
    std::vector<PickHit> pick(const Ray& ray, const PickOptions& options = {});
    // Navigation: a capsule (radius, and the height of its cylinder part, along y) moved
    // from `start` by `motion` through the mirrored shapes, stopping short of what it meets
    // and sliding along it (collide and slide, up to three bounces). Returns where it ends.
    glm::dvec3 slide(const glm::dvec3& start, const glm::dvec3& motion, double radius, double height);
    std::size_t objects() const;
    std::uint64_t rebuilds() const;  // meshes (re)built from scratch, for tests
    std::uint64_t refits() const;  // BVH refits of deformed meshes

private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

// The ray from a pose's position along its forward axis (-z): a controller's pointer or, for
// the head, the gaze.
Ray ray_from_pose(const glm::dvec3& position, const glm::dquat& orientation);

}  // namespace vergence::interaction
