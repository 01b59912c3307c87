#include "interaction/pick_rays.h"

#include <algorithm>
#include <cmath>

#include <glm/geometric.hpp>

namespace vergence::interaction {

glm::dvec2 screen_point(stereo::OutputMode mode, stereo::Extent window, glm::dvec2 pixel) {
    // Pixel centres: (x + 0.5) / width from the left, rows from the top.
    double u = (pixel.x + 0.5) / window.width, v = 1.0 - (pixel.y + 0.5) / window.height;
    switch (mode) {
        case stereo::OutputMode::side_by_side:
        case stereo::OutputMode::side_by_side_half:
            u = std::fmod(u * 2.0, 1.0);  // each half is the whole screen
            break;
        case stereo::OutputMode::top_bottom:
        case stereo::OutputMode::top_bottom_half: v = std::fmod(v * 2.0, 1.0); break;
        default: break;
    }
    return {u, v};
}

Ray mouse_ray(const stereo::Screen& s, const glm::dvec3& centre_eye, glm::dvec2 uv,
              const runtime::ViewPlatform& platform) {
    const glm::dvec3 on_screen =
        s.lower_left + uv.x * (s.lower_right - s.lower_left) + uv.y * (s.upper_left - s.lower_left);
    const glm::dmat4 w = platform.world_from_tracking();
    const glm::dvec3 from(w * glm::dvec4(centre_eye, 1.0)), to(w * glm::dvec4(on_screen, 1.0));
    return {from, glm::normalize(to - from)};
}

std::vector<PickHit> pick_cone(PickWorld& world, const Ray& ray, double half_angle, const PickOptions& options) {
    auto hits = world.pick(ray, options);
    if (!hits.empty() || half_angle <= 0) return hits;
    const glm::dvec3 d = glm::normalize(ray.direction);
    const glm::dvec3 a = glm::normalize(glm::cross(d, std::abs(d.y) < 0.9 ? glm::dvec3(0, 1, 0) : glm::dvec3(1, 0, 0)));
    const glm::dvec3 b = glm::cross(d, a);
    for (int k = 0; k < 8; ++k) {
        const double phi = 2 * M_PI * k / 8;
        const glm::dvec3 dir =
            std::cos(half_angle) * d + std::sin(half_angle) * (std::cos(phi) * a + std::sin(phi) * b);
        for (PickHit& h : world.pick({ray.origin, dir}, options)) hits.push_back(h);
    }
    std::sort(hits.begin(), hits.end(), [](const PickHit& x, const PickHit& y) { return x.distance < y.distance; });
    if (!options.all && hits.size() > 1) hits.resize(1);
    return hits;
}

}  // namespace vergence::interaction
