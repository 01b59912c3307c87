// glTF 2.0 models (through tinygltf, which only gltf_model.cpp includes): the node
// hierarchy, meshes with their skins' joints and weights, materials (base colour factor and
// texture), skins and animations (LINEAR, STEP and CUBICSPLINE samplers). Every accessor is
// read with its bounds checked, so a malformed file is an error naming the accessor, mesh or
// node, never a crash. Posing follows the glTF rules: a node's local matrix is T * R * S (or
// its matrix), times outside an animation's keys clamp to its first or last key, rotations
// slerp; a skinned vertex's world position is sum of w_i * globalJoint_i * inverseBind_i * p,
// the skinned mesh node's own transform ignored.
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include <glm/gtc/quaternion.hpp>
#include <glm/mat4x4.hpp>
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>
#include <glm/vec4.hpp>

#include "base/result.h"
#include "runtime/dynamic/skinning.h"

namespace vergence::runtime {

struct GltfNode {
    std::string name;
    int parent = -1;
    std::vector<int> children;
    glm::dvec3 translation{0.0};
    glm::dquat rotation{1.0, 0.0, 0.0, 0.0};
    glm::dvec3 scale{1.0};
    std::optional<glm::dmat4> matrix;  // instead of TRS (not animated)
    int mesh = -1, skin = -1;
};

struct GltfPrimitive {
    SkinData skin;  // positions, normals; joints and weights when skinned
    std::vector<glm::vec2> uvs;  // TEXCOORD_0, or empty
    std::vector<glm::vec4> colors;  // COLOR_0, or empty
    std::vector<std::uint32_t> indices;  // triangles
    int material = -1;
    bool skinned() const { return !skin.joints.empty(); }
};

struct GltfMesh {
    std::string name;
    std::vector<GltfPrimitive> primitives;
};

struct GltfSkin {
    std::string name;
    std::vector<int> joints;  // node indices
    std::vector<glm::mat4> inverse_bind;  // one per joint (identity when the file has none)
};

struct GltfImage {
    int width = 0, height = 0;
    std::vector<std::uint8_t> rgba;  // sRGB-encoded RGBA8, top row first
};

struct GltfMaterial {
    std::string name;
    glm::vec4 base_color{1.0f};  // linear RGBA factor
    int base_color_image = -1;  // index into images, or -1
    bool double_sided = false;
};

struct GltfSampler {
    enum class Interpolation { linear, step, cubicspline } interpolation = Interpolation::linear;
    std::vector<float> times;
    std::vector<glm::vec4> values;  // cubicspline: in-tangent, value, out-tangent per key
    int components = 4;  // of each output value in the file (3: translation, scale)
};

struct GltfChannel {
    int node = -1;
    enum class Path { translation, rotation, scale, weights } path = Path::translation;
    int sampler = -1;
};

struct GltfAnimation {
    std::string name;
    std::vector<GltfChannel> channels;
    std::vector<GltfSampler> samplers;
    double duration_s = 0;  // the last key time
};

// One skinned primitive posed in world coordinates.
struct PosedPrimitive {
    std::string name;  // the mesh's name (with "#k" for its k-th primitive when it has several)
    int node = -1, mesh = -1, primitive = -1;
    SkinnedVertices vertices;
};

class GltfModel {
public:
    // A .gltf (JSON, with its buffers and images beside it or embedded) or a .glb.
    static Result<GltfModel> load(const std::string& path);
    // The same from bytes (binary glTF when they start with "glTF"); external files resolve
    // against base_dir.
    static Result<GltfModel> load_from_memory(std::span<const std::uint8_t> bytes, const std::string& base_dir,
                                              const std::string& origin);

    std::vector<GltfNode> nodes;
    std::vector<int> roots;  // the scene's root nodes
    std::vector<GltfMesh> meshes;
    std::vector<GltfSkin> skins;
    std::vector<GltfMaterial> materials;
    std::vector<GltfImage> images;
    std::vector<GltfAnimation> animations;
    std::vector<std::string> warnings;

    // The animation called `name` (empty: the first), or an error listing the clips.
    Result<int> find_animation(const std::string& name) const;
    // Every node's local matrix (T * R * S, or its matrix) at time t (seconds) of animation
    // `animation` (-1: at rest).
    std::vector<glm::dmat4> local_matrices(int animation, double t) const;
    // Every node's global matrix: at time t, or from the local matrices.
    std::vector<glm::dmat4> global_matrices(int animation, double t) const;
    std::vector<glm::dmat4> global_matrices(const std::vector<glm::dmat4>& local) const;
    // globalJoint_i * inverseBind_i for each joint of a skin.
    std::vector<glm::mat4> joint_matrices(int skin, const std::vector<glm::dmat4>& globals) const;
    // An error ("ORIGIN: node N ...") when a node's global matrix at time t is not finite in
    // 32-bit floats (values that overflow when multiplied down a hierarchy).
    Status check_pose(int animation, double t, const std::string& origin) const;
    // Every skinned primitive of every node that has a mesh and a skin, skinned on the CPU.
    std::vector<PosedPrimitive> pose_skinned(int animation, double t, SkinningMethod method) const;
};

// A model and the clip a command asked for (empty: the first; -1 when the model has none),
// loaded together: what `vergence skin`, `pick` and `demo gltf` start from. Errors name the
// file.
struct GltfModelAndClip {
    GltfModel model;
    int clip = -1;
};
Result<GltfModelAndClip> load_model_and_clip(const std::string& path, const std::string& clip);

// The seconds a command poses a model (or a scene) at: within what the runtime's clock holds
// either way (Time counts nanoseconds in 64 bits: about 292 years). Times before a clip's
// first key pose it at that key.
inline constexpr double kMaxPoseTime_s = 9.2e9;
// "FLAG VALUE: ..." for a time that is NaN, infinite or beyond +-kMaxPoseTime_s.
Status check_pose_time(const std::string& flag, double seconds);

// An error naming the first vertex of `v` (position or normal) that is not finite, as node
// transforms too large for 32-bit floats leave them; `what` names the mesh and the time.
Status check_finite(const SkinnedVertices& v, const std::string& what);

// A sampler's value at time t: clamped outside its keys, LINEAR lerp (slerp for
// rotations), STEP, or CUBICSPLINE Hermite; rotations normalized.
glm::dvec4 sample(const GltfSampler& s, double t, bool rotation);

}  // namespace vergence::runtime
