// Posing a glTF model at a time: sampling its animation channels (glTF 2.0 section 3.11 and
// Appendix C), composing node matrices down the hierarchy, and skinning its meshes.
#include "runtime/gltf/gltf_model.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/quaternion.hpp>

namespace vergence::runtime {

glm::dvec4 sample(const GltfSampler& s, double t, bool rotation) {
    const std::size_t n = s.times.size();
    const bool cubic = s.interpolation == GltfSampler::Interpolation::cubicspline;
    auto value = [&](std::size_t k) { return glm::dvec4(s.values[cubic ? 3 * k + 1 : k]); };
    auto finish = [&](glm::dvec4 v) {
        if (rotation) {
            const double l = glm::length(v);
            if (l > 0) v /= l;
        }
        return v;
    };
    if (n == 0) return glm::dvec4(0.0);
    if (!(t > s.times.front()) || n == 1) return finish(value(0));  // NaN too: the first key
    if (t >= s.times.back()) return finish(value(n - 1));
    // The key at or before t, compared in double (t rounded to float could reach the last
    // key and leave no key after it).
    const auto after = std::upper_bound(s.times.begin(), s.times.end(), t, [](double x, float key) { return x < key; });
    const auto k = static_cast<std::size_t>(after - s.times.begin()) - 1;
    const double t0 = s.times[k], t1 = s.times[k + 1], d = t1 - t0;
    const double u = d > 0 ? std::clamp((t - t0) / d, 0.0, 1.0) : 0.0;
    switch (s.interpolation) {
        case GltfSampler::Interpolation::step: return finish(value(k));
        case GltfSampler::Interpolation::linear: {
            if (!rotation) return glm::mix(value(k), value(k + 1), u);
            // Keys normalized first (some files store them slightly off unit length), then slerp.
            auto q = [&](std::size_t i) {
                const glm::dvec4 v = glm::normalize(value(i));
                return glm::dquat(v.w, v.x, v.y, v.z);
            };
            const glm::dquat r = glm::slerp(q(k), q(k + 1), u);
            return finish({r.x, r.y, r.z, r.w});
        }
        case GltfSampler::Interpolation::cubicspline: {
            // glTF 2.0 Appendix C: p(u) = (2u^3 - 3u^2 + 1) v_k + (u^3 - 2u^2 + u) d b_k
            //                          + (-2u^3 + 3u^2) v_k+1 + (u^3 - u^2) d a_k+1
            const glm::dvec4 vk(s.values[3 * k + 1]), bk(s.values[3 * k + 2]), vk1(s.values[3 * (k + 1) + 1]),
                ak1(s.values[3 * (k + 1)]);
            const double u2 = u * u, u3 = u2 * u;
            return finish((2 * u3 - 3 * u2 + 1) * vk + (u3 - 2 * u2 + u) * d * bk + (-2 * u3 + 3 * u2) * vk1 +
                          (u3 - u2) * d * ak1);
        }
    }
    return finish(value(k));
}

Status check_pose_time(const std::string& flag, double seconds) {
    // Before a clip's first key is a time too: the pose clamps to the first key (issue 7).
    if (seconds >= -kMaxPoseTime_s && seconds <= kMaxPoseTime_s) return {};
    char typed[40];
    std::snprintf(typed, sizeof typed, "%g", seconds);
    const std::string limit = std::to_string(static_cast<long long>(kMaxPoseTime_s));
    return Error{flag + " " + typed + ": expected seconds from -" + limit + " to " + limit + " (a finite number)"};
}

Status check_finite(const SkinnedVertices& v, const std::string& what) {
    for (const auto* set : {&v.positions, &v.normals})
        for (std::size_t i = 0; i < set->size(); ++i) {
            const glm::vec3 p = (*set)[i];
            if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z))
                return Error{what + ": vertex " + std::to_string(i) + (set == &v.normals ? "'s normal" : "") +
                             " is not finite (the model's transforms overflow 32-bit floats)"};
        }
    return {};
}

Result<int> GltfModel::find_animation(const std::string& name) const {
    if (animations.empty()) return Error{"the model has no animations"};
    if (name.empty()) return 0;
    std::string names;
    for (std::size_t i = 0; i < animations.size(); ++i) {
        if (animations[i].name == name) return static_cast<int>(i);
        names += (names.empty() ? "" : ", ") + (animations[i].name.empty() ? "(unnamed)" : animations[i].name);
    }
    return Error{"no clip '" + name + "'; the model has: " + names};
}

std::vector<glm::dmat4> GltfModel::local_matrices(int animation, double t) const {
    std::vector<glm::dvec3> tr(nodes.size()), sc(nodes.size());
    std::vector<glm::dquat> rot(nodes.size());
    for (std::size_t i = 0; i < nodes.size(); ++i) {
        tr[i] = nodes[i].translation;
        rot[i] = nodes[i].rotation;
        sc[i] = nodes[i].scale;
    }
    std::vector<bool> animated(nodes.size(), false);
    if (animation >= 0 && static_cast<std::size_t>(animation) < animations.size()) {
        const GltfAnimation& a = animations[static_cast<std::size_t>(animation)];
        for (const GltfChannel& c : a.channels) {
            const auto n = static_cast<std::size_t>(c.node);
            const GltfSampler& s = a.samplers[static_cast<std::size_t>(c.sampler)];
            if (c.path == GltfChannel::Path::weights) continue;
            const glm::dvec4 v = sample(s, t, c.path == GltfChannel::Path::rotation);
            animated[n] = true;
            if (c.path == GltfChannel::Path::translation) tr[n] = glm::dvec3(v);
            else if (c.path == GltfChannel::Path::scale) sc[n] = glm::dvec3(v);
            else rot[n] = glm::dquat(v.w, v.x, v.y, v.z);
        }
    }
    std::vector<glm::dmat4> local(nodes.size());
    for (std::size_t i = 0; i < nodes.size(); ++i) {
        if (nodes[i].matrix && !animated[i]) {
            local[i] = *nodes[i].matrix;
        } else {
            local[i] =
                glm::translate(glm::dmat4(1.0), tr[i]) * glm::mat4_cast(rot[i]) * glm::scale(glm::dmat4(1.0), sc[i]);
        }
    }
    return local;
}

std::vector<glm::dmat4> GltfModel::global_matrices(const std::vector<glm::dmat4>& local) const {
    std::vector<glm::dmat4> global(nodes.size(), glm::dmat4(1.0));
    // Parents before children: walk from the roots of every tree.
    std::vector<int> stack;
    for (std::size_t i = 0; i < nodes.size(); ++i)
        if (nodes[i].parent < 0) stack.push_back(static_cast<int>(i));
    while (!stack.empty()) {
        const int i = stack.back();
        stack.pop_back();
        const auto u = static_cast<std::size_t>(i);
        global[u] = nodes[u].parent < 0 ? local[u] : global[static_cast<std::size_t>(nodes[u].parent)] * local[u];
        for (int c : nodes[u].children) stack.push_back(c);
    }
    return global;
}

std::vector<glm::dmat4> GltfModel::global_matrices(int animation, double t) const {
    return global_matrices(local_matrices(animation, t));
}

Status GltfModel::check_pose(int animation, double t, const std::string& origin) const {
    const auto globals = global_matrices(animation, t);
    for (std::size_t i = 0; i < globals.size(); ++i)
        for (int c = 0; c < 4; ++c)
            for (int r = 0; r < 4; ++r)
                if (!(std::abs(globals[i][c][r]) <= std::numeric_limits<float>::max()))
                    return Error{origin + ": node " + std::to_string(i) + "'s transform at " + std::to_string(t) +
                                 " s is not finite in 32-bit floats (its or its parents' values are too large)"};
    return {};
}

std::vector<glm::mat4> GltfModel::joint_matrices(int skin, const std::vector<glm::dmat4>& globals) const {
    const GltfSkin& s = skins[static_cast<std::size_t>(skin)];
    std::vector<glm::mat4> out(s.joints.size());
    for (std::size_t j = 0; j < s.joints.size(); ++j)
        out[j] = glm::mat4(globals[static_cast<std::size_t>(s.joints[j])] * glm::dmat4(s.inverse_bind[j]));
    return out;
}

std::vector<PosedPrimitive> GltfModel::pose_skinned(int animation, double t, SkinningMethod method) const {
    const auto globals = global_matrices(animation, t);
    std::vector<PosedPrimitive> out;
    for (std::size_t i = 0; i < nodes.size(); ++i) {
        const GltfNode& n = nodes[i];
        if (n.mesh < 0 || n.skin < 0) continue;
        const auto joints = joint_matrices(n.skin, globals);
        const GltfMesh& mesh = meshes[static_cast<std::size_t>(n.mesh)];
        for (std::size_t k = 0; k < mesh.primitives.size(); ++k) {
            if (!mesh.primitives[k].skinned()) continue;
            PosedPrimitive p;
            p.name = mesh.name.empty() ? (n.name.empty() ? "mesh " + std::to_string(n.mesh) : n.name) : mesh.name;
            if (mesh.primitives.size() > 1) p.name += "#" + std::to_string(k);
            p.node = static_cast<int>(i);
            p.mesh = n.mesh;
            p.primitive = static_cast<int>(k);
            skin(mesh.primitives[k].skin, joints, method, p.vertices);
            out.push_back(std::move(p));
        }
    }
    return out;
}

}  // namespace vergence::runtime
