// Skinning on the CPU: a skin's vertices moved by joint matrices, by linear blend skinning
// (the glTF formula: p' = sum of w_i * J_i * p, J_i = globalJoint_i * inverseBind_i) or by
// dual-quaternion skinning (Kavan, Collins, Zara and O'Sullivan, "Geometric Skinning with
// Approximate Dual Quaternion Blending", ACM TOG 27(4), 2008: blend unit dual quaternions
// with signs aligned to the first influence, normalize by the real part's length). The same
// joint matrices feed the GPU's vertex shader, so what is drawn and what is picked agree.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include <glm/ext/vector_uint4_sized.hpp>
#include <glm/mat4x4.hpp>
#include <glm/vec3.hpp>
#include <glm/vec4.hpp>

namespace vergence::runtime {

enum class SkinningMethod { lbs, dqs };

// A skinned surface at rest: positions and normals (in the skin's bind space), and per
// vertex one or more sets of four joint indices and weights (glTF's JOINTS_n, WEIGHTS_n).
struct SkinData {
    std::vector<glm::vec3> positions, normals;
    std::vector<std::vector<glm::u16vec4>> joints;  // [set][vertex]
    std::vector<std::vector<glm::vec4>> weights;  // [set][vertex], all sets summing to 1
    std::size_t vertex_count() const { return positions.size(); }
};

struct SkinnedVertices {
    std::vector<glm::vec3> positions, normals;
};

// Whether a joint matrix scales or shears (its 3x3 part is not a rotation): DQS cannot carry
// that, so vertices it influences are blended linearly instead.
bool has_scale(const glm::mat4& m, float tolerance = 1e-4f);

// Moves every vertex by the joint matrices (one per joint index). Normals are transformed
// by the blended matrix's inverse transpose (LBS) or the blended rotation (DQS) and
// renormalized.
void skin(const SkinData& skin, std::span<const glm::mat4> joint_matrices, SkinningMethod method, SkinnedVertices& out);

// One vertex, for tests and tools.
glm::vec3 skin_position_lbs(const SkinData& skin, std::size_t vertex, std::span<const glm::mat4> joint_matrices);

}  // namespace vergence::runtime
