// Where tracking space sits in the world (Java 3D's ViewPlatform): the rig works in tracking
// metres, the scene in its own units. world_units_per_metre is the world scale: above 1 the
// viewer is a giant looking at a miniature, below 1 an ant in a large world. Eye separation,
// and so parallax, stay physical either way.
#pragma once

#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/quaternion.hpp>
#include <glm/mat4x4.hpp>

namespace vergence::runtime {

struct ViewPlatform {
    glm::dvec3 origin{0.0};  // the world point at the tracking origin
    glm::dquat orientation{1.0, 0.0, 0.0, 0.0};  // tracking axes in the world
    double world_units_per_metre = 1.0;

    glm::dmat4 world_from_tracking() const {
        return glm::translate(glm::dmat4(1.0), origin) * glm::mat4_cast(orientation) *
               glm::scale(glm::dmat4(1.0), glm::dvec3(world_units_per_metre));
    }
    glm::dmat4 tracking_from_world() const { return glm::inverse(world_from_tracking()); }
};

}  // namespace vergence::runtime
