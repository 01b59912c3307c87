// Triangle meshes as the renderer draws them: interleaved float vertices, 32-bit indices.
#pragma once

#include <cstdint>
#include <vector>

#include <glm/vec3.hpp>
#include <glm/vec4.hpp>

#include "runtime/scene/bounds.h"

namespace vergence::runtime {

struct Vertex {
    glm::vec3 position{0.0f};
    glm::vec3 normal{0.0f, 0.0f, 1.0f};  // unit length
    glm::vec4 color{1.0f};               // linear RGBA, used when the material asks for it
};

struct Mesh {
    std::vector<Vertex> vertices;
    std::vector<std::uint32_t> indices;  // triangle list, counter-clockwise front faces

    std::size_t triangle_count() const { return indices.size() / 3; }
    Aabb bounds() const;
    // The smallest-ish sphere around the vertices (centre of the box, farthest vertex).
    BoundingSphere bounding_sphere() const;
};

}  // namespace vergence::runtime
