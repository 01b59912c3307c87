#include "runtime/scene/depth_range.h"

#include <algorithm>
#include <array>
#include <vector>

#include <glm/geometric.hpp>

namespace vergence::runtime {
namespace {

using Plane = glm::dvec4;  // inside when dot(xyz, p) + w >= 0

std::array<Plane, 6> eye_space_planes(const stereo::Frustum& f) {
    // Side planes pass through the eye and the window's edges on the near plane.
    const double n = f.near;
    auto through_origin = [](glm::dvec3 a, glm::dvec3 b) { return Plane(glm::normalize(glm::cross(a, b)), 0.0); };
    const glm::dvec3 bl{f.left, f.bottom, -n}, br{f.right, f.bottom, -n}, tl{f.left, f.top, -n}, tr{f.right, f.top, -n};
    return {through_origin(bl, tl), through_origin(tr, br),   through_origin(br, bl),
            through_origin(tl, tr), Plane(0, 0, -1, -f.near), Plane(0, 0, 1, f.far)};
}

// Sutherland-Hodgman: clips a convex polygon against one plane.
void clip(std::vector<glm::dvec3>& poly, const Plane& p, std::vector<glm::dvec3>& scratch) {
    scratch.clear();
    const std::size_t n = poly.size();
    for (std::size_t i = 0; i < n; ++i) {
        const glm::dvec3& a = poly[i];
        const glm::dvec3& b = poly[(i + 1) % n];
        const double da = glm::dot(glm::dvec3(p), a) + p.w, db = glm::dot(glm::dvec3(p), b) + p.w;
        if (da >= 0) scratch.push_back(a);
        if ((da >= 0) != (db >= 0)) scratch.push_back(a + (b - a) * (da / (da - db)));
    }
    poly.swap(scratch);
}

}  // namespace

std::optional<DepthRange> visible_depth_range(std::span<const DrawItem> items, const glm::dmat4& view_from_world,
                                              const stereo::Frustum& frustum) {
    const auto planes = eye_space_planes(frustum);
    const double fscale = frustum.far / frustum.near;
    const std::array<glm::dvec3, 8> frustum_corners = {
        glm::dvec3{frustum.left, frustum.bottom, -frustum.near},
        glm::dvec3{frustum.right, frustum.bottom, -frustum.near},
        glm::dvec3{frustum.left, frustum.top, -frustum.near},
        glm::dvec3{frustum.right, frustum.top, -frustum.near},
        glm::dvec3{frustum.left, frustum.bottom, -frustum.near} * fscale,
        glm::dvec3{frustum.right, frustum.bottom, -frustum.near} * fscale,
        glm::dvec3{frustum.left, frustum.top, -frustum.near} * fscale,
        glm::dvec3{frustum.right, frustum.top, -frustum.near} * fscale};
    const glm::dmat4 world_from_view = glm::inverse(view_from_world);

    double lo = 1e300, hi = -1e300;
    std::vector<glm::dvec3> poly, scratch;
    auto take = [&](const glm::dvec3& p) {
        lo = std::min(lo, -p.z);
        hi = std::max(hi, -p.z);
    };
    // Faces of a box as corner indices (bit 0: x, bit 1: y, bit 2: z at max).
    static constexpr int kFaces[6][4] = {{0, 2, 6, 4}, {1, 5, 7, 3}, {0, 4, 5, 1},
                                         {2, 3, 7, 6}, {0, 1, 3, 2}, {4, 6, 7, 5}};
    for (const DrawItem& item : items) {
        const Aabb& box = item.bounds.box;
        if (box.empty()) continue;
        std::array<glm::dvec3, 8> c;
        for (int i = 0; i < 8; ++i) {
            const glm::dvec3 w{(i & 1) ? box.max.x : box.min.x, (i & 2) ? box.max.y : box.min.y,
                               (i & 4) ? box.max.z : box.min.z};
            c[i] = glm::dvec3(view_from_world * glm::dvec4(w, 1.0));
        }
        for (const auto& face : kFaces) {
            poly.assign({c[face[0]], c[face[1]], c[face[2]], c[face[3]]});
            for (const auto& p : planes) {
                clip(poly, p, scratch);
                if (poly.empty()) break;
            }
            for (const auto& p : poly) take(p);
        }
        // Frustum corners inside the box: the viewer's frustum may end inside a large box.
        for (const auto& fc : frustum_corners) {
            const glm::dvec3 w(world_from_view * glm::dvec4(fc, 1.0));
            if (glm::all(glm::greaterThanEqual(w, box.min)) && glm::all(glm::lessThanEqual(w, box.max))) take(fc);
        }
    }
    if (lo > hi) return std::nullopt;
    return DepthRange{lo, hi};
}

}  // namespace vergence::runtime
