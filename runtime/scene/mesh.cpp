#include "runtime/scene/mesh.h"

#include <algorithm>

#include <glm/geometric.hpp>

namespace vergence::runtime {

Aabb Mesh::bounds() const {
    Aabb b;
    for (const auto& v : vertices) b.add(glm::dvec3(v.position));
    return b;
}

BoundingSphere Mesh::bounding_sphere() const {
    const Aabb b = bounds();
    if (b.empty()) return {};
    const glm::dvec3 c = b.centre();
    double r2 = 0;
    for (const auto& v : vertices) {
        const glm::dvec3 d = glm::dvec3(v.position) - c;
        r2 = std::max(r2, glm::dot(d, d));
    }
    return {c, std::sqrt(r2)};
}

}  // namespace vergence::runtime
