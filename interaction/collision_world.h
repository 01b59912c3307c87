// Collision detection (Java 3D's WakeupOnCollisionEntry, Exit and Movement): armed shapes,
// and fixed volumes, tested pair by pair every fixed step with a fresh narrow-phase test
// (Bullet's contactPairTest), so an event is on exactly the step it happens: Bullet's
// broad-phase overlaps report an exit late and its cached manifolds go stale for teleported
// objects, so neither decides here. Precision by bounds (the shape's sphere, box or a capsule
// around its box) or by geometry (its triangles, through GImpact).
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <glm/vec3.hpp>

#include "runtime/scene/scene.h"

namespace vergence::interaction {

enum class CollisionPrecision { sphere, box, capsule, geometry };

struct CollisionEvent {
    enum class Kind { entry, exit, movement } kind = Kind::entry;
    std::string a, b;  // the two names (a shape's, or a volume's)
    std::int64_t step = 0;  // the fixed step it happened on
};

std::string_view collision_kind_name(CollisionEvent::Kind k);

class CollisionWorld {
public:
    CollisionWorld();
    ~CollisionWorld();
    CollisionWorld(const CollisionWorld&) = delete;
    CollisionWorld& operator=(const CollisionWorld&) = delete;

    // Arms a shape: it is tested against every other armed shape and volume.
    void arm(const runtime::Shape* shape, CollisionPrecision precision);
    // A fixed box in world coordinates that armed shapes enter and leave.
    void add_volume(const std::string& name, const glm::dvec3& centre, const glm::dvec3& half_extents);

    // One fixed step: the armed shapes where the scene has them now (a shape switched off
    // or removed is absent), every pair tested, the events in pair order.
    std::vector<CollisionEvent> step(runtime::Scene& scene, std::int64_t step_index);
    bool in_contact(const std::string& a, const std::string& b) const;

private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

}  // namespace vergence::interaction
