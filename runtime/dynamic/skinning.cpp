#include "runtime/dynamic/skinning.h"

#include <cmath>

#include <glm/geometric.hpp>
#include <glm/gtc/quaternion.hpp>
#include <glm/mat3x3.hpp>

namespace vergence::runtime {
namespace {

// A unit dual quaternion: real part (the rotation) and dual part (half the translation
// times the rotation).
struct DualQuat {
    glm::vec4 real;  // x, y, z, w
    glm::vec4 dual;
};

DualQuat dual_quat(const glm::mat4& m) {
    const glm::quat q = glm::normalize(glm::quat_cast(glm::mat3(m)));
    const glm::vec3 t(m[3]);
    // dual = 0.5 * (t, 0) * q
    const glm::quat d = glm::quat(0.0f, t.x, t.y, t.z) * q * 0.5f;
    return {{q.x, q.y, q.z, q.w}, {d.x, d.y, d.z, d.w}};
}

// The cofactor matrix of the upper 3x3 (det * inverse transpose): maps normals.
glm::mat3 cofactor(const glm::mat3& m) {
    return glm::mat3(glm::cross(m[1], m[2]), glm::cross(m[2], m[0]), glm::cross(m[0], m[1]));
}

glm::vec3 safe_normalize(const glm::vec3& v) {
    const float l = glm::length(v);
    return l > 0 ? v / l : v;
}

}  // namespace

bool has_scale(const glm::mat4& m, float tolerance) {
    const glm::mat3 r(m);
    const glm::mat3 rtr = glm::transpose(r) * r;  // identity for a rotation
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j)
            if (std::abs(rtr[i][j] - (i == j ? 1.0f : 0.0f)) > tolerance) return true;
    return glm::determinant(r) < 0;  // a reflection is not a rotation either
}

glm::vec3 skin_position_lbs(const SkinData& s, std::size_t v, std::span<const glm::mat4> joints) {
    glm::vec4 p(0.0f);
    const glm::vec4 rest(s.positions[v], 1.0f);
    for (std::size_t set = 0; set < s.joints.size(); ++set)
        for (int k = 0; k < 4; ++k) {
            const float w = s.weights[set][v][k];
            if (w != 0) p += w * (joints[s.joints[set][v][k]] * rest);
        }
    return glm::vec3(p);
}

void skin(const SkinData& s, std::span<const glm::mat4> joints, SkinningMethod method, SkinnedVertices& out) {
    const std::size_t n = s.vertex_count();
    const bool have_normals = s.normals.size() == n;
    out.positions.resize(n);
    out.normals.resize(have_normals ? n : 0);  // a surface without normals gets none
    std::vector<DualQuat> dq;
    std::vector<char> scaled;
    if (method == SkinningMethod::dqs) {
        dq.reserve(joints.size());
        scaled.reserve(joints.size());
        for (const glm::mat4& j : joints) {
            dq.push_back(dual_quat(j));
            scaled.push_back(has_scale(j));
        }
    }
    for (std::size_t v = 0; v < n; ++v) {
        bool lbs = method == SkinningMethod::lbs;
        if (!lbs)
            for (std::size_t set = 0; set < s.joints.size() && !lbs; ++set)
                for (int k = 0; k < 4; ++k)
                    if (s.weights[set][v][k] != 0 && scaled[s.joints[set][v][k]]) lbs = true;
        if (lbs) {
            // The blended matrix (3x4 part), then the point and the normal through it.
            glm::mat4 m(0.0f);
            for (std::size_t set = 0; set < s.joints.size(); ++set) {
                const glm::u16vec4 j = s.joints[set][v];
                const glm::vec4 w = s.weights[set][v];
                for (int k = 0; k < 4; ++k)
                    if (w[k] != 0) {
                        const glm::mat4& jm = joints[j[k]];
                        m[0] += w[k] * jm[0];
                        m[1] += w[k] * jm[1];
                        m[2] += w[k] * jm[2];
                        m[3] += w[k] * jm[3];
                    }
            }
            out.positions[v] = glm::vec3(m * glm::vec4(s.positions[v], 1.0f));
            if (have_normals) out.normals[v] = safe_normalize(cofactor(glm::mat3(m)) * s.normals[v]);
            continue;
        }
        // Dual quaternions, signs aligned with the first influence (the shortest path).
        glm::vec4 b0(0.0f), be(0.0f);
        glm::vec4 pivot(0.0f);
        bool have_pivot = false;
        for (std::size_t set = 0; set < s.joints.size(); ++set) {
            const glm::u16vec4 j = s.joints[set][v];
            const glm::vec4 w = s.weights[set][v];
            for (int k = 0; k < 4; ++k) {
                if (w[k] == 0) continue;
                const DualQuat& d = dq[j[k]];
                if (!have_pivot) {
                    pivot = d.real;
                    have_pivot = true;
                }
                const float sw = glm::dot(d.real, pivot) < 0 ? -w[k] : w[k];
                b0 += sw * d.real;
                be += sw * d.dual;
            }
        }
        const float len = glm::length(b0);
        if (!(len > 0)) {
            out.positions[v] = s.positions[v];
            if (have_normals) out.normals[v] = s.normals[v];
            continue;
        }
        const glm::vec4 c0 = b0 / len, ce = be / len;
        const glm::vec3 r(c0), d(ce);
        const float rw = c0.w, dw = ce.w;
        const glm::vec3 p = s.positions[v];
        // Rotation by the real part, translation 2 (rw d - dw r + r x d).
        const glm::vec3 rotated = p + 2.0f * glm::cross(r, glm::cross(r, p) + rw * p);
        out.positions[v] = rotated + 2.0f * (rw * d - dw * r + glm::cross(r, d));
        if (have_normals) {
            const glm::vec3 nn = s.normals[v];
            out.normals[v] = safe_normalize(nn + 2.0f * glm::cross(r, glm::cross(r, nn) + rw * nn));
        }
    }
}

}  // namespace vergence::runtime
