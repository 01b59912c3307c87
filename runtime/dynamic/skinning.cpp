#include "runtime/dynamic/skinning.h"

#include <cmath>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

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

// Linear blend skinning of one set of four influences, straight-line code without branches
// on the weights (a zero weight adds nothing). With SSE (every x86-64) the blended matrix's
// columns, the point and the cofactor normal are computed four lanes at a time.
void lbs_one_set(const SkinData& s, std::span<const glm::mat4> joints, bool have_normals, SkinnedVertices& out) {
    const std::size_t n = s.vertex_count();
    const glm::u16vec4* jv = s.joints[0].data();
    const glm::vec4* wv = s.weights[0].data();
#if defined(__SSE2__)
    static_assert(sizeof(glm::mat4) == 64 && sizeof(glm::vec4) == 16, "glm::mat4 is four packed columns");
    const float* base = &joints[0][0][0];
    auto col = [&](std::size_t joint, int c) {
        return _mm_loadu_ps(base + joint * 16 + static_cast<std::size_t>(c) * 4);
    };
    // cross(a, b) for the xyz lanes: a.yzx * b.zxy - a.zxy * b.yzx.
    auto cross = [](__m128 a, __m128 b) {
        const __m128 a_yzx = _mm_shuffle_ps(a, a, _MM_SHUFFLE(3, 0, 2, 1)),
                     b_yzx = _mm_shuffle_ps(b, b, _MM_SHUFFLE(3, 0, 2, 1));
        const __m128 c = _mm_sub_ps(_mm_mul_ps(a, b_yzx), _mm_mul_ps(a_yzx, b));
        return _mm_shuffle_ps(c, c, _MM_SHUFFLE(3, 0, 2, 1));
    };
    for (std::size_t v = 0; v < n; ++v) {
        const glm::u16vec4 j = jv[v];
        const __m128 w = _mm_loadu_ps(&wv[v].x);
        const __m128 wx = _mm_shuffle_ps(w, w, 0x00), wy = _mm_shuffle_ps(w, w, 0x55), wz = _mm_shuffle_ps(w, w, 0xAA),
                     ww = _mm_shuffle_ps(w, w, 0xFF);
        __m128 c[4];
        for (int k = 0; k < 4; ++k)
            c[k] = _mm_add_ps(_mm_add_ps(_mm_mul_ps(wx, col(j.x, k)), _mm_mul_ps(wy, col(j.y, k))),
                              _mm_add_ps(_mm_mul_ps(wz, col(j.z, k)), _mm_mul_ps(ww, col(j.w, k))));
        const glm::vec3 p = s.positions[v];
        const __m128 r = _mm_add_ps(_mm_add_ps(_mm_mul_ps(c[0], _mm_set1_ps(p.x)), _mm_mul_ps(c[1], _mm_set1_ps(p.y))),
                                    _mm_add_ps(_mm_mul_ps(c[2], _mm_set1_ps(p.z)), c[3]));
        alignas(16) float o[4];
        _mm_store_ps(o, r);
        out.positions[v] = {o[0], o[1], o[2]};
        if (have_normals) {
            const glm::vec3 nn = s.normals[v];
            const __m128 m = _mm_add_ps(_mm_add_ps(_mm_mul_ps(cross(c[1], c[2]), _mm_set1_ps(nn.x)),
                                                   _mm_mul_ps(cross(c[2], c[0]), _mm_set1_ps(nn.y))),
                                        _mm_mul_ps(cross(c[0], c[1]), _mm_set1_ps(nn.z)));
            _mm_store_ps(o, m);
            out.normals[v] = safe_normalize({o[0], o[1], o[2]});
        }
    }
#else
    for (std::size_t v = 0; v < n; ++v) {
        const glm::u16vec4 j = jv[v];
        const glm::vec4 w = wv[v];
        const glm::mat4 &a = joints[j.x], &b = joints[j.y], &c = joints[j.z], &d = joints[j.w];
        const glm::vec4 c0 = w.x * a[0] + w.y * b[0] + w.z * c[0] + w.w * d[0];
        const glm::vec4 c1 = w.x * a[1] + w.y * b[1] + w.z * c[1] + w.w * d[1];
        const glm::vec4 c2 = w.x * a[2] + w.y * b[2] + w.z * c[2] + w.w * d[2];
        const glm::vec4 c3 = w.x * a[3] + w.y * b[3] + w.z * c[3] + w.w * d[3];
        const glm::vec3 p = s.positions[v];
        out.positions[v] = glm::vec3(c0 * p.x + c1 * p.y + c2 * p.z + c3);
        if (have_normals) {
            const glm::vec3 x(c0), y(c1), z(c2), nn = s.normals[v];
            out.normals[v] =
                safe_normalize(glm::cross(y, z) * nn.x + glm::cross(z, x) * nn.y + glm::cross(x, y) * nn.z);
        }
    }
#endif
}

// Dual-quaternion skinning of one set of four influences without scaled joints, four lanes
// at a time with SSE: the blend of real and dual parts, one reciprocal square root's worth
// of normalization, then p' = p + 2 r x (r x p + w p) + 2 (w d - dw r + r x d).
void dqs_one_set(const SkinData& s, const std::vector<DualQuat>& dq, bool have_normals, SkinnedVertices& out) {
    const std::size_t n = s.vertex_count();
    const glm::u16vec4* jv = s.joints[0].data();
    const glm::vec4* wv = s.weights[0].data();
#if defined(__SSE2__)
    auto cross = [](__m128 a, __m128 b) {
        const __m128 a_yzx = _mm_shuffle_ps(a, a, _MM_SHUFFLE(3, 0, 2, 1)),
                     b_yzx = _mm_shuffle_ps(b, b, _MM_SHUFFLE(3, 0, 2, 1));
        const __m128 c = _mm_sub_ps(_mm_mul_ps(a, b_yzx), _mm_mul_ps(a_yzx, b));
        return _mm_shuffle_ps(c, c, _MM_SHUFFLE(3, 0, 2, 1));
    };
    auto dot4 = [](__m128 a, __m128 b) {
        __m128 m = _mm_mul_ps(a, b);
        m = _mm_add_ps(m, _mm_shuffle_ps(m, m, _MM_SHUFFLE(2, 3, 0, 1)));
        return _mm_add_ps(m, _mm_shuffle_ps(m, m, _MM_SHUFFLE(1, 0, 3, 2)));  // the sum in every lane
    };
    const __m128 two = _mm_set1_ps(2.0f), zero = _mm_setzero_ps();
    for (std::size_t v = 0; v < n; ++v) {
        const glm::u16vec4 j = jv[v];
        const glm::vec4 w = wv[v];
        const __m128 ar = _mm_loadu_ps(&dq[j.x].real.x), br = _mm_loadu_ps(&dq[j.y].real.x),
                     cr = _mm_loadu_ps(&dq[j.z].real.x), dr = _mm_loadu_ps(&dq[j.w].real.x);
        // Signs against the first influence (Kavan et al.'s pivot): negate where dot < 0.
        auto signed_weight = [&](__m128 q, float wk) {
            const __m128 neg = _mm_cmplt_ps(dot4(ar, q), zero);
            const __m128 wkv = _mm_set1_ps(wk);
            return _mm_or_ps(_mm_and_ps(neg, _mm_sub_ps(zero, wkv)), _mm_andnot_ps(neg, wkv));
        };
        const __m128 wa = _mm_set1_ps(w.x), wb = signed_weight(br, w.y), wc = signed_weight(cr, w.z),
                     wd = signed_weight(dr, w.w);
        const __m128 b0 = _mm_add_ps(_mm_add_ps(_mm_mul_ps(wa, ar), _mm_mul_ps(wb, br)),
                                     _mm_add_ps(_mm_mul_ps(wc, cr), _mm_mul_ps(wd, dr)));
        const __m128 be = _mm_add_ps(
            _mm_add_ps(_mm_mul_ps(wa, _mm_loadu_ps(&dq[j.x].dual.x)), _mm_mul_ps(wb, _mm_loadu_ps(&dq[j.y].dual.x))),
            _mm_add_ps(_mm_mul_ps(wc, _mm_loadu_ps(&dq[j.z].dual.x)), _mm_mul_ps(wd, _mm_loadu_ps(&dq[j.w].dual.x))));
        const __m128 inv = _mm_div_ps(_mm_set1_ps(1.0f), _mm_sqrt_ps(dot4(b0, b0)));
        const __m128 r = _mm_mul_ps(b0, inv), d = _mm_mul_ps(be, inv);
        const __m128 rw = _mm_shuffle_ps(r, r, 0xFF), dw = _mm_shuffle_ps(d, d, 0xFF);
        const glm::vec3 pp = s.positions[v];
        const __m128 p = _mm_setr_ps(pp.x, pp.y, pp.z, 0.0f);
        const __m128 rotated = _mm_add_ps(p, _mm_mul_ps(two, cross(r, _mm_add_ps(cross(r, p), _mm_mul_ps(rw, p)))));
        const __m128 moved = _mm_add_ps(
            rotated, _mm_mul_ps(two, _mm_add_ps(_mm_sub_ps(_mm_mul_ps(rw, d), _mm_mul_ps(dw, r)), cross(r, d))));
        alignas(16) float o[4];
        _mm_store_ps(o, moved);
        out.positions[v] = {o[0], o[1], o[2]};
        if (have_normals) {
            const glm::vec3 nv = s.normals[v];
            const __m128 nn = _mm_setr_ps(nv.x, nv.y, nv.z, 0.0f);
            _mm_store_ps(o, _mm_add_ps(nn, _mm_mul_ps(two, cross(r, _mm_add_ps(cross(r, nn), _mm_mul_ps(rw, nn))))));
            out.normals[v] = {o[0], o[1], o[2]};  // a rotation keeps unit length
        }
    }
#else
    for (std::size_t v = 0; v < n; ++v) {
        const glm::u16vec4 j = jv[v];
        const glm::vec4 w = wv[v];
        const DualQuat &a = dq[j.x], &b = dq[j.y], &c = dq[j.z], &d = dq[j.w];
        const float sb = glm::dot(a.real, b.real) < 0 ? -w.y : w.y;
        const float sc = glm::dot(a.real, c.real) < 0 ? -w.z : w.z;
        const float sd = glm::dot(a.real, d.real) < 0 ? -w.w : w.w;
        const glm::vec4 b0 = w.x * a.real + sb * b.real + sc * c.real + sd * d.real;
        const glm::vec4 be = w.x * a.dual + sb * b.dual + sc * c.dual + sd * d.dual;
        const float inv = 1.0f / std::sqrt(glm::dot(b0, b0));
        const glm::vec3 r = glm::vec3(b0) * inv, dd = glm::vec3(be) * inv;
        const float rw = b0.w * inv, dw = be.w * inv;
        const glm::vec3 p = s.positions[v];
        out.positions[v] =
            p + 2.0f * glm::cross(r, glm::cross(r, p) + rw * p) + 2.0f * (rw * dd - dw * r + glm::cross(r, dd));
        if (have_normals) {
            const glm::vec3 nn = s.normals[v];
            out.normals[v] = nn + 2.0f * glm::cross(r, glm::cross(r, nn) + rw * nn);
        }
    }
#endif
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
    // The common case, one set of four influences: straight-line code without branches on
    // the weights (a zero weight adds nothing), so the compiler keeps it in SIMD registers.
    if (s.joints.size() == 1 && method == SkinningMethod::lbs) {
        lbs_one_set(s, joints, have_normals, out);
        return;
    }
    if (s.joints.size() == 1 && method == SkinningMethod::dqs) {
        bool any_scaled = false;
        for (char c : scaled) any_scaled |= c != 0;
        if (!any_scaled) {
            dqs_one_set(s, dq, have_normals, out);
            return;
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
