// The scene graph, after Java 3D's: groups, transform groups, switches and shapes. Each node
// keeps its world-space bounds (box and sphere), recomputed upward by Scene::update_bounds.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include <glm/mat4x4.hpp>
#include <glm/vec3.hpp>

#include "runtime/scene/bounds.h"
#include "runtime/scene/mesh.h"

namespace vergence::runtime {

// An image for texturing: sRGB-encoded RGBA8, top row first.
struct TextureImage {
    int width = 0, height = 0;
    std::vector<std::uint8_t> rgba;
};

// Surface appearance for Blinn-Phong lighting, colours in linear RGB.
struct Material {
    // Opaque shapes are drawn first, front to back; then blended ones back to front, without
    // writing depth: alpha (over) or additive (glowing: sparks, fire).
    enum class Blend { opaque, alpha, additive };
    glm::vec3 ambient{0.2f};
    glm::vec3 diffuse{0.8f};
    glm::vec3 specular{0.0f};
    glm::vec3 emissive{0.0f};
    float shininess = 32.0f;  // Blinn-Phong exponent
    bool vertex_color = false;  // use the mesh's vertex colours for ambient and diffuse
    bool two_sided = false;  // light and draw back faces (open surfaces)
    bool unlit = false;  // the colour as is (vertex colour or diffuse, times the texture), no lights
    Blend blend = Blend::opaque;
    float opacity = 1.0f;  // times the vertex colour's and the texture's alpha, when blended
    // Base colour texture (sRGB RGBA8, top row first), multiplying the diffuse and ambient
    // colours; sampled at the mesh's uv.
    std::shared_ptr<const TextureImage> texture;
};

class Group;

class Node {
public:
    enum class Kind { group, transform, switch_group, shape };

    virtual ~Node() = default;
    Node(const Node&) = delete;
    Node& operator=(const Node&) = delete;

    Kind kind() const { return kind_; }
    const std::string& name() const { return name_; }
    Group* parent() const { return parent_; }
    // World-space bounds as of the last Scene::update_bounds().
    const Bounds& world_bounds() const { return bounds_; }

protected:
    Node(Kind kind, std::string name) : kind_(kind), name_(std::move(name)) {}

private:
    friend class Group;
    friend class Scene;
    Kind kind_;
    std::string name_;
    Group* parent_ = nullptr;
    Bounds bounds_;
};

class Group : public Node {
public:
    explicit Group(std::string name = {}) : Node(Kind::group, std::move(name)) {}

    // Adds a child and returns it, typed, for further set-up.
    template <class T>
    T* add(std::unique_ptr<T> child) {
        T* raw = child.get();
        adopt(std::move(child));
        return raw;
    }
    const std::vector<std::unique_ptr<Node>>& children() const { return children_; }

protected:
    Group(Kind kind, std::string name) : Node(kind, std::move(name)) {}

private:
    void adopt(std::unique_ptr<Node> child);
    std::vector<std::unique_ptr<Node>> children_;
};

// A group whose children are placed by a local-to-parent matrix (Java 3D's TransformGroup).
class Transform : public Group {
public:
    explicit Transform(std::string name = {}, const glm::dmat4& m = glm::dmat4(1.0))
        : Group(Kind::transform, std::move(name)), matrix_(m) {}
    const glm::dmat4& matrix() const { return matrix_; }
    void set_matrix(const glm::dmat4& m) { matrix_ = m; }
    // Whether pick behaviours (rotate, translate, zoom, grab) may move it: Java 3D's
    // ALLOW_TRANSFORM_WRITE capability. Off by default, so animated transforms stay theirs.
    void set_writable(bool w) { writable_ = w; }
    bool writable() const { return writable_; }

private:
    glm::dmat4 matrix_;
    bool writable_ = false;
};

// The node's local-to-world matrix now: its own transform (if it is one) and its ancestors'.
glm::dmat4 world_matrix(const Node& node);

// A group that shows none, all, or one of its children (Java 3D's Switch).
class Switch : public Group {
public:
    static constexpr int kNone = -1;
    static constexpr int kAll = -2;
    explicit Switch(std::string name = {}, int which = kAll)
        : Group(Kind::switch_group, std::move(name)), which_(which) {}
    int which() const { return which_; }
    void set_which(int which) { which_ = which; }
    bool shows(std::size_t child) const {
        return which_ == kAll || (which_ >= 0 && static_cast<std::size_t>(which_) == child);
    }

private:
    int which_;
};

// A mesh with a material (Java 3D's Shape3D). Meshes may be shared between shapes.
class Shape : public Node {
public:
    Shape(std::string name, std::shared_ptr<const Mesh> mesh, const Material& material);
    const std::shared_ptr<const Mesh>& mesh() const { return mesh_; }
    const Material& material() const { return material_; }
    void set_material(const Material& m) { material_ = m; }
    const Aabb& local_box() const { return local_box_; }
    const BoundingSphere& local_sphere() const { return local_sphere_; }
    // A deforming mesh's bounds change: its owner says where they are now.
    void set_local_bounds(const Aabb& box, const BoundingSphere& sphere) {
        local_box_ = box;
        local_sphere_ = sphere;
    }
    // A skinned mesh drawn on the GPU: the joint matrices (world from bind space) its
    // vertex shader blends. The shape's own world matrix still applies after them.
    void set_joints(std::shared_ptr<const std::vector<glm::mat4>> joints) { joints_ = std::move(joints); }
    const std::shared_ptr<const std::vector<glm::mat4>>& joints() const { return joints_; }
    // A deforming shape's vertices as they are now (CPU-skinned, in the shape's space; the
    // mesh's triangles), for picking and collision; nullptr: the mesh's own vertices.
    // `deformed_revision` changes whenever they do.
    void set_deformed(const std::vector<glm::vec3>* positions) {
        deformed_ = positions;
        ++deformed_revision_;
    }
    const std::vector<glm::vec3>* deformed() const { return deformed_; }
    std::uint64_t deformed_revision() const { return deformed_revision_; }
    // Which pick layers the shape is on (a bit mask; default layer 1; 0: not in the pick
    // world at all, neither picked nor met by navigation).
    void set_layers(std::uint32_t layers) { layers_ = layers; }
    std::uint32_t layers() const { return layers_; }

private:
    std::shared_ptr<const Mesh> mesh_;
    std::shared_ptr<const std::vector<glm::mat4>> joints_;
    const std::vector<glm::vec3>* deformed_ = nullptr;
    std::uint64_t deformed_revision_ = 0;
    std::uint32_t layers_ = 1;
    Material material_;
    Aabb local_box_;
    BoundingSphere local_sphere_;
};

}  // namespace vergence::runtime
