#include "runtime/scene/scene.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace vergence::runtime {

std::string_view fog_mode_name(FogMode m) {
    switch (m) {
        case FogMode::none: return "none";
        case FogMode::linear: return "linear";
        case FogMode::exp: return "exp";
        case FogMode::exp2: return "exp2";
    }
    return "none";
}

double fog_factor(const Fog& fog, double d) {
    double f = 1.0;
    switch (fog.mode) {
        case FogMode::none: return 1.0;
        case FogMode::linear: f = (fog.end - d) / (fog.end - fog.start); break;
        case FogMode::exp: f = std::exp(-fog.density * d); break;
        case FogMode::exp2: f = std::exp(-(fog.density * d) * (fog.density * d)); break;
    }
    return std::clamp(f, 0.0, 1.0);
}

Scene::Scene() : root_(std::make_unique<Group>("root")) {}

Behavior* Scene::add_behavior(std::unique_ptr<Behavior> b) {
    if (!b) throw std::invalid_argument("Scene::add_behavior: null");
    behaviors_.push_back(std::move(b));
    return behaviors_.back().get();
}

void Scene::update(Time t) {
    for (auto& b : behaviors_) b->update(t);
}

ViewBehavior* Scene::add_view_behavior(std::unique_ptr<ViewBehavior> b) {
    if (!b) throw std::invalid_argument("Scene::add_view_behavior: null");
    view_behaviors_.push_back(std::move(b));
    return view_behaviors_.back().get();
}

void Scene::update_view(const Viewer& viewer) {
    for (auto& b : view_behaviors_) b->update_view(viewer);
}

void Scene::collect(std::vector<DrawItem>& out) {
    out.clear();
    visit(*root_, glm::dmat4(1.0), out);
}

Bounds Scene::visit(Node& n, const glm::dmat4& parent_world, std::vector<DrawItem>& out) {
    Bounds b;
    if (n.kind() == Node::Kind::shape) {
        auto& shape = static_cast<Shape&>(n);
        b = transform_bounds(shape.local_box(), shape.local_sphere(), parent_world);
        out.push_back({&shape, parent_world, b});
    } else {
        auto& group = static_cast<Group&>(n);
        const glm::dmat4 world =
            n.kind() == Node::Kind::transform ? parent_world * static_cast<Transform&>(n).matrix() : parent_world;
        const auto* sw = n.kind() == Node::Kind::switch_group ? static_cast<Switch*>(&n) : nullptr;
        const auto& children = group.children();
        for (std::size_t i = 0; i < children.size(); ++i) {
            if (sw && !sw->shows(i)) continue;
            b.add(visit(*children[i], world, out));
        }
    }
    n.bounds_ = b;
    return b;
}

}  // namespace vergence::runtime
