// What the pick world and the collision world both hold of Bullet: a collision world with its
// configuration, dispatcher and broadphase (no dynamics: Vergence moves the objects), the
// conversion of vectors, and a triangle array over a mesh's vertices and indices. Private to
// interaction/: only its .cpp files include it (and with it Bullet's headers).
#pragma once

#include <memory>
#include <vector>

#include <btBulletCollisionCommon.h>
#include <glm/vec3.hpp>

namespace vergence::interaction {

struct BulletWorld {
    btDefaultCollisionConfiguration config;
    btCollisionDispatcher dispatcher{&config};
    btDbvtBroadphase broadphase;
    btCollisionWorld world{&dispatcher, &broadphase, &config};
};

inline btVector3 bt(const glm::dvec3& v) {
    return {static_cast<btScalar>(v.x), static_cast<btScalar>(v.y), static_cast<btScalar>(v.z)};
}

// A triangle array over `vertices` (x, y, z each) and `indices` (three a triangle); both must
// outlive it and stay where they are.
inline std::unique_ptr<btTriangleIndexVertexArray> triangle_array(std::vector<int>& indices,
                                                                  std::vector<btScalar>& vertices) {
    return std::make_unique<btTriangleIndexVertexArray>(
        static_cast<int>(indices.size() / 3), indices.data(), static_cast<int>(3 * sizeof(int)),
        static_cast<int>(vertices.size() / 3), vertices.data(), static_cast<int>(3 * sizeof(btScalar)));
}

}  // namespace vergence::interaction
