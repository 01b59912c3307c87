// Triangle meshes as the renderer draws them: interleaved float vertices, 32-bit indices.
#pragma once

#include <cstdint>
#include <vector>

#include <glm/ext/vector_uint4_sized.hpp>
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>
#include <glm/vec4.hpp>

#include "runtime/scene/bounds.h"

namespace vergence::runtime {

struct Vertex {
    glm::vec3 position{0.0f};
    glm::vec3 normal{0.0f, 0.0f, 1.0f};  // unit length
    glm::vec4 color{1.0f};  // linear RGBA, used when the material asks for it
    glm::vec2 uv{0.0f};  // texture coordinates (glTF's: v down the image)
};

struct Mesh {
    std::vector<Vertex> vertices;
    std::vector<std::uint32_t> indices;  // triangle list, counter-clockwise front faces
    // A skinned mesh's four joints and weights per vertex, for the GPU (empty otherwise).
    std::vector<glm::u16vec4> joints;
    std::vector<glm::vec4> weights;
    // Bumped by whoever changes the vertices (a morph, CPU skinning), so the renderer
    // uploads them again.
    std::uint64_t revision = 0;

    std::size_t triangle_count() const { return indices.size() / 3; }
    Aabb bounds() const;
    // The smallest-ish sphere around the vertices (centre of the box, farthest vertex).
    BoundingSphere bounding_sphere() const;
};

}  // namespace vergence::runtime
