// Triangle meshes as the renderer draws them: interleaved float vertices, 32-bit indices.
#pragma once

#include <cstdint>
#include <optional>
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

// Camera-facing sprites drawn instanced (particles): the mesh's vertices are one quad whose
// corners' position x and y (-1 or 1) go along `right` and `up` (unit axes of the view plane in
// the mesh's space) by each sprite's half size; its uv, normal and indices as drawn. Each sprite
// is a centre (xyz) and size (w), and a colour (linear RGBA, as a vertex colour).
struct Sprites {
    std::vector<glm::vec4> centre_size;
    std::vector<glm::vec4> color;
    glm::vec3 right{1.0f, 0.0f, 0.0f}, up{0.0f, 1.0f, 0.0f};
};

struct Mesh {
    std::vector<Vertex> vertices;
    std::vector<std::uint32_t> indices;  // triangle list, counter-clockwise front faces
    // A skinned mesh's four joints and weights per vertex, for the GPU (empty otherwise).
    std::vector<glm::u16vec4> joints;
    std::vector<glm::vec4> weights;
    // Instanced sprites (particles): then the vertices stay and the sprites change.
    std::optional<Sprites> sprites;
    // Bumped by whoever changes the vertices (a morph, CPU skinning) or the sprites, so the
    // renderer uploads them again.
    std::uint64_t revision = 0;

    std::size_t triangle_count() const { return indices.size() / 3; }
    Aabb bounds() const;
    // The smallest-ish sphere around the vertices (centre of the box, farthest vertex).
    BoundingSphere bounding_sphere() const;
};

}  // namespace vergence::runtime
