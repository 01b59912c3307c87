// Morphing (Java 3D's Morph): N meshes with one-to-one corresponding vertices and the same
// triangles, blended by weights that sum to 1 (off by more than 1e-4 is refused, as Java 3D
// does): positions, colours and texture coordinates linearly, normals linearly and then
// renormalized. A MorphInterpolator drives the weights from an Alpha.
#pragma once

#include <memory>
#include <span>
#include <vector>

#include "base/result.h"
#include "runtime/animation/interpolators.h"
#include "runtime/scene/mesh.h"

namespace vergence::runtime {

class Morph {
public:
    // The targets must share their vertex count and index list; the first is the start.
    static Result<Morph> create(std::vector<std::shared_ptr<const Mesh>> targets);
    std::size_t size() const { return targets_.size(); }
    // Blends into the output mesh (and bumps its revision); the weights must sum to 1.
    Status set_weights(std::span<const double> weights);
    const std::vector<double>& weights() const { return weights_; }
    // The blended mesh, shared with the shape that draws it.
    const std::shared_ptr<Mesh>& mesh() const { return out_; }

private:
    std::vector<std::shared_ptr<const Mesh>> targets_;
    std::vector<double> weights_;
    std::shared_ptr<Mesh> out_;
};

// Alpha a in [0, 1] runs through the targets in order: with N targets, a = k / (N - 1) is
// target k, and between two neighbours the weights cross-fade.
class MorphInterpolator final : public Behavior {
public:
    MorphInterpolator(const Alpha& alpha, Morph* morph) : alpha_(alpha), morph_(morph) {}
    void update(Time t) override;
    static std::vector<double> weights_at(double alpha, std::size_t targets);

private:
    Alpha alpha_;
    Morph* morph_;
};

}  // namespace vergence::runtime
