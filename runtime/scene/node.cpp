#include "runtime/scene/node.h"

#include <stdexcept>

namespace vergence::runtime {

void Group::adopt(std::unique_ptr<Node> child) {
    if (!child) throw std::invalid_argument("Group::add: null child");
    if (child->parent_) throw std::logic_error("Group::add: node already has a parent");
    child->parent_ = this;
    children_.push_back(std::move(child));
}

Shape::Shape(std::string name, std::shared_ptr<const Mesh> mesh, const Material& material)
    : Node(Kind::shape, std::move(name)), mesh_(std::move(mesh)), material_(material) {
    if (!mesh_) throw std::invalid_argument("Shape: null mesh");
    local_box_ = mesh_->bounds();
    local_sphere_ = mesh_->bounding_sphere();
}

glm::dmat4 world_matrix(const Node& node) {
    glm::dmat4 m(1.0);
    for (const Node* n = &node; n; n = n->parent())
        if (n->kind() == Node::Kind::transform) m = static_cast<const Transform*>(n)->matrix() * m;
    return m;
}

}  // namespace vergence::runtime
