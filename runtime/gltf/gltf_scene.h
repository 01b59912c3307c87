// A glTF model in the scene graph, animated: a transform per node, a shape per primitive,
// and a behaviour that poses the model each fixed update (its clip looping). Skinned
// primitives are drawn by the GPU from the same joint matrices the CPU skins with
// (GPU skinning needs one set of four influences and at most 64 joints; otherwise, and for
// dual-quaternion meshes, the CPU-skinned vertices are uploaded instead). The CPU-skinned
// vertices of the current pose are kept for picking and collision: what is drawn and what
// is picked are the same surface.
#pragma once

#include <memory>
#include <vector>

#include "base/result.h"
#include "runtime/animation/interpolators.h"
#include "runtime/gltf/gltf_model.h"
#include "runtime/scene/scene.h"

namespace vergence::runtime {

struct GltfSceneOptions {
    int clip = -1;  // the animation to play (-1: none, the model at rest)
    SkinningMethod method = SkinningMethod::lbs;
    bool gpu_skinning = true;
};

class GltfAnimator final : public Behavior {
public:
    // Builds the model's nodes under `parent` and poses it at time 0.
    static GltfAnimator* add(Scene& scene, Group& parent, std::shared_ptr<const GltfModel> model,
                             const GltfSceneOptions& options);
    void update(Time t) override;  // t: the scene's time; the clip loops over its duration
    // Poses the model at `seconds` into its clip without looping (times outside the keys
    // clamp), as `vergence skin` and `vergence pick` do.
    void pose_at(double seconds) { pose(seconds); }

    struct SkinnedPart {
        int node = -1, mesh = -1, primitive = -1;
        Shape* shape = nullptr;
        std::shared_ptr<Mesh> mesh_data;  // what the shape draws
        std::shared_ptr<std::vector<glm::mat4>> joints;  // GPU path: the joint matrices
        bool gpu = false;
        SkinData rest;  // the primitive at rest, with the normals drawn
        SkinnedVertices deformed;  // CPU-skinned, world (model) space
    };
    // Every skinned primitive with its vertices in the current pose.
    const std::vector<SkinnedPart>& skinned() const { return skinned_; }
    // The model's box in the current pose (model space).
    const Aabb& bounds() const { return bounds_; }
    double seconds() const { return seconds_; }

private:
    GltfAnimator(std::shared_ptr<const GltfModel> model, const GltfSceneOptions& o) : model_(std::move(model)), o_(o) {}
    void pose(double seconds);

    std::shared_ptr<const GltfModel> model_;
    GltfSceneOptions o_;
    std::vector<Transform*> node_transforms_;
    std::vector<SkinnedPart> skinned_;
    std::vector<std::pair<int, Aabb>> rigid_;  // the node and mesh box of each shape under a node transform
    Aabb bounds_;
    double seconds_ = 0;
};

// A mesh for the renderer from a glTF primitive at rest (smooth normals computed when the
// file has none).
std::shared_ptr<Mesh> gltf_mesh(const GltfPrimitive& p);
Material gltf_material(const GltfModel& model, int material, bool vertex_colors);

}  // namespace vergence::runtime
