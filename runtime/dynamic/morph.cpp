#include "runtime/dynamic/morph.h"

#include <algorithm>
#include <cmath>
#include <string>

#include <glm/geometric.hpp>

namespace vergence::runtime {

Result<Morph> Morph::create(std::vector<std::shared_ptr<const Mesh>> targets) {
    if (targets.empty()) return Error{"a morph needs at least one mesh"};
    for (std::size_t i = 1; i < targets.size(); ++i) {
        if (targets[i]->vertices.size() != targets[0]->vertices.size())
            return Error{"morph target " + std::to_string(i) + " has " + std::to_string(targets[i]->vertices.size()) +
                         " vertices, target 0 has " + std::to_string(targets[0]->vertices.size())};
        if (targets[i]->indices != targets[0]->indices)
            return Error{"morph target " + std::to_string(i) + " has other triangles than target 0"};
    }
    Morph m;
    m.targets_ = std::move(targets);
    m.out_ = std::make_shared<Mesh>(*m.targets_[0]);
    m.weights_.assign(m.targets_.size(), 0.0);
    m.weights_[0] = 1.0;
    return m;
}

Status Morph::set_weights(std::span<const double> w) {
    if (w.size() != targets_.size())
        return Error{"morph: " + std::to_string(w.size()) + " weights for " + std::to_string(targets_.size()) +
                     " meshes"};
    double sum = 0;
    for (double x : w) sum += x;
    // javax.media.j3d.Morph.setWeights: "sum of all weights is NOT 1.0" beyond 1e-4.
    if (!(std::abs(sum - 1.0) <= 1e-4))
        return Error{"morph weights sum to " + std::to_string(sum) + ", not 1 (within 1e-4)"};
    weights_.assign(w.begin(), w.end());
    Mesh& out = *out_;
    for (std::size_t v = 0; v < out.vertices.size(); ++v) {
        glm::dvec3 p(0.0), n(0.0);
        glm::dvec4 c(0.0);
        glm::dvec2 uv(0.0);
        for (std::size_t k = 0; k < targets_.size(); ++k) {
            if (w[k] == 0) continue;
            const Vertex& t = targets_[k]->vertices[v];
            p += w[k] * glm::dvec3(t.position);
            n += w[k] * glm::dvec3(t.normal);
            c += w[k] * glm::dvec4(t.color);
            uv += w[k] * glm::dvec2(t.uv);
        }
        Vertex& o = out.vertices[v];
        o.position = glm::vec3(p);
        const double l = glm::length(n);
        o.normal = l > 0 ? glm::vec3(n / l) : targets_[0]->vertices[v].normal;
        o.color = glm::vec4(c);
        o.uv = glm::vec2(uv);
    }
    ++out.revision;
    return {};
}

std::vector<double> MorphInterpolator::weights_at(double alpha, std::size_t targets) {
    std::vector<double> w(targets, 0.0);
    if (targets == 1) {
        w[0] = 1;
        return w;
    }
    const double x = std::clamp(alpha, 0.0, 1.0) * static_cast<double>(targets - 1);
    const auto k = std::min(static_cast<std::size_t>(x), targets - 2);
    const double f = x - static_cast<double>(k);
    w[k] = 1 - f;
    w[k + 1] = f;
    return w;
}

void MorphInterpolator::update(Time t) {
    const auto w = weights_at(alpha_.value(t), morph_->size());
    (void)morph_->set_weights(w);  // always sums to 1
}

}  // namespace vergence::runtime
