#include "runtime/gltf/gltf_scene.h"

#include <cmath>

#include <glm/geometric.hpp>

namespace vergence::runtime {

std::shared_ptr<Mesh> gltf_mesh(const GltfPrimitive& p) {
    auto m = std::make_shared<Mesh>();
    const std::size_t n = p.skin.positions.size();
    m->vertices.resize(n);
    m->indices = p.indices;
    std::vector<glm::vec3> normals = p.skin.normals;
    if (normals.size() != n) {
        // Smooth normals: area-weighted face normals summed per vertex.
        normals.assign(n, glm::vec3(0.0f));
        for (std::size_t i = 0; i + 2 < p.indices.size(); i += 3) {
            const auto a = p.indices[i], b = p.indices[i + 1], c = p.indices[i + 2];
            const glm::vec3 f =
                glm::cross(p.skin.positions[b] - p.skin.positions[a], p.skin.positions[c] - p.skin.positions[a]);
            normals[a] += f;
            normals[b] += f;
            normals[c] += f;
        }
        for (auto& v : normals) v = glm::length(v) > 0 ? glm::normalize(v) : glm::vec3(0, 1, 0);
    }
    for (std::size_t i = 0; i < n; ++i) {
        Vertex& v = m->vertices[i];
        v.position = p.skin.positions[i];
        v.normal = normals[i];
        if (i < p.uvs.size()) v.uv = p.uvs[i];
        if (i < p.colors.size()) v.color = p.colors[i];
    }
    if (p.skin.joints.size() == 1) {
        m->joints = p.skin.joints[0];
        m->weights = p.skin.weights[0];
    }
    return m;
}

Material gltf_material(const GltfModel& model, int index, bool vertex_colors) {
    Material m;
    m.vertex_color = vertex_colors;
    m.specular = glm::vec3(0.04f);  // glTF's dielectric F0, as a small highlight
    m.shininess = 24.0f;
    if (index < 0) {
        m.ambient = m.diffuse = glm::vec3(0.8f);
        return m;
    }
    const GltfMaterial& g = model.materials[static_cast<std::size_t>(index)];
    m.ambient = m.diffuse = glm::vec3(g.base_color);
    m.two_sided = g.double_sided;
    if (g.base_color_image >= 0) {
        const GltfImage& im = model.images[static_cast<std::size_t>(g.base_color_image)];
        auto t = std::make_shared<TextureImage>();
        t->width = im.width;
        t->height = im.height;
        t->rgba = im.rgba;
        m.texture = std::move(t);
    }
    return m;
}

GltfAnimator* GltfAnimator::add(Scene& scene, Group& parent, std::shared_ptr<const GltfModel> model,
                                const GltfSceneOptions& o) {
    std::unique_ptr<GltfAnimator> a(new GltfAnimator(std::move(model), o));
    const GltfModel& m = *a->model_;
    // The skinned meshes sit directly under the model's root (glTF ignores their node's
    // transform); every node gets a transform for its rigid meshes and children.
    Transform* root = parent.add(std::make_unique<Transform>("gltf"));
    a->node_transforms_.assign(m.nodes.size(), nullptr);
    std::vector<int> stack(m.roots.rbegin(), m.roots.rend());
    std::vector<Group*> parent_of(m.nodes.size(), root);
    while (!stack.empty()) {
        const int i = stack.back();
        stack.pop_back();
        const auto u = static_cast<std::size_t>(i);
        if (a->node_transforms_[u]) continue;
        const GltfNode& n = m.nodes[u];
        Transform* t =
            parent_of[u]->add(std::make_unique<Transform>(n.name.empty() ? "node " + std::to_string(i) : n.name));
        a->node_transforms_[u] = t;
        if (n.mesh >= 0) {
            const GltfMesh& mesh = m.meshes[static_cast<std::size_t>(n.mesh)];
            for (std::size_t k = 0; k < mesh.primitives.size(); ++k) {
                const GltfPrimitive& p = mesh.primitives[k];
                // Shapes are named after their glTF node (what a pick reports), else the mesh.
                const std::string name = (!n.name.empty()     ? n.name
                                          : mesh.name.empty() ? "mesh " + std::to_string(n.mesh)
                                                              : mesh.name) +
                                         (mesh.primitives.size() > 1 ? "#" + std::to_string(k) : "");
                auto data = gltf_mesh(p);
                const Material mat = gltf_material(m, p.material, !p.colors.empty());
                if (p.skinned() && n.skin >= 0) {
                    SkinnedPart part;
                    part.node = i;
                    part.mesh = n.mesh;
                    part.primitive = static_cast<int>(k);
                    part.mesh_data = data;
                    // Skinned with the normals drawn (computed ones when the file has none).
                    part.rest = p.skin;
                    if (part.rest.normals.size() != part.rest.positions.size()) {
                        part.rest.normals.clear();
                        for (const Vertex& v : data->vertices) part.rest.normals.push_back(v.normal);
                    }
                    part.gpu = o.gpu_skinning && o.method == SkinningMethod::lbs && p.skin.joints.size() == 1 &&
                               m.skins[static_cast<std::size_t>(n.skin)].joints.size() <= 64;
                    if (!part.gpu) {
                        data->joints.clear();
                        data->weights.clear();
                    }
                    part.shape = root->add(std::make_unique<Shape>(name, data, mat));
                    if (part.gpu) {
                        part.joints = std::make_shared<std::vector<glm::mat4>>();
                        part.shape->set_joints(part.joints);
                    }
                    a->skinned_.push_back(std::move(part));
                } else {
                    t->add(std::make_unique<Shape>(name, data, mat));
                    a->rigid_.push_back({i, data->bounds()});
                }
            }
        }
        for (int c : n.children) {
            parent_of[static_cast<std::size_t>(c)] = t;
            stack.push_back(c);
        }
    }
    a->pose(0);
    return static_cast<GltfAnimator*>(scene.add_behavior(std::move(a)));
}

void GltfAnimator::update(Time t) {
    double s = to_seconds(t);
    if (o_.clip >= 0) {
        const double d = model_->animations[static_cast<std::size_t>(o_.clip)].duration_s;
        s = d > 0 ? std::fmod(std::max(s, 0.0), d) : 0.0;
    }
    pose(s);
}

void GltfAnimator::pose(double seconds) {
    seconds_ = seconds;
    const GltfModel& m = *model_;
    const auto locals = m.local_matrices(o_.clip, seconds);
    const auto globals = m.global_matrices(locals);
    bounds_ = Aabb{};
    // Each transform holds its node's local matrix (its parent's transform is above it): no
    // inverse of a parent's matrix, which a scale of 0 makes singular.
    for (std::size_t i = 0; i < m.nodes.size(); ++i)
        if (node_transforms_[i]) node_transforms_[i]->set_matrix(locals[i]);
    for (const auto& [node, box] : rigid_) bounds_.add(box.transformed(globals[static_cast<std::size_t>(node)]));
    for (SkinnedPart& part : skinned_) {
        const GltfNode& n = m.nodes[static_cast<std::size_t>(part.node)];
        const auto joints = m.joint_matrices(n.skin, globals);
        skin(part.rest, joints, o_.method, part.deformed);
        Aabb box;
        for (const glm::vec3& v : part.deformed.positions) box.add(glm::dvec3(v));
        bounds_.add(box);
        if (part.gpu) {
            *part.joints = joints;
        } else {
            // The CPU's vertices are what is drawn.
            for (std::size_t v = 0; v < part.mesh_data->vertices.size(); ++v) {
                part.mesh_data->vertices[v].position = part.deformed.positions[v];
                if (v < part.deformed.normals.size()) part.mesh_data->vertices[v].normal = part.deformed.normals[v];
            }
            ++part.mesh_data->revision;
        }
        part.shape->set_local_bounds(box, sphere_around(box));
        part.shape->set_deformed(&part.deformed.positions);
    }
}

}  // namespace vergence::runtime
