// The depth range of what an eye can see: the nearest and farthest eye-space depth of the
// parts of the shapes' world boxes that lie inside the eye's frustum. Used for the parallax
// report, so it is computed exactly for the boxes (faces clipped against the frustum,
// frustum corners inside a box added), not from their spheres.
#pragma once

#include <optional>
#include <span>

#include <glm/mat4x4.hpp>

#include "runtime/scene/scene.h"
#include "stereo/frustum.h"

namespace vergence::runtime {

struct DepthRange {
    double near_m = 0, far_m = 0;  // positive distances in front of the eye
};

// view_from_world maps world coordinates to the eye space of `frustum` (metres, looking
// down -z). Empty when no box reaches into the frustum.
std::optional<DepthRange> visible_depth_range(std::span<const DrawItem> items, const glm::dmat4& view_from_world,
                                              const stereo::Frustum& frustum);

}  // namespace vergence::runtime
