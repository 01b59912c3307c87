// Viewing frusta and their OpenGL projection matrices (right-handed eye space looking down
// -z, clip z in [-w, w]).
#pragma once

#include <glm/mat4x4.hpp>

namespace vergence::stereo {

// The window of a perspective frustum on its near plane, in metres of eye space (the
// arguments of glFrustum).
struct Frustum {
    double left = -1, right = 1, bottom = -1, top = 1, near = 0.1, far = 100;
};

// Field of view as OpenXR's XrFovf: angles in radians, left and down negative.
struct FovAngles {
    double left = 0, right = 0, up = 0, down = 0;
};

// glFrustum's matrix. Equals xr_linear.h's XrMatrix4x4f_CreateProjection for OpenGL when the
// window is near * tan(angles).
glm::dmat4 projection_matrix(const Frustum& f);

// The frustum whose window on the near plane is near * tan(angle) on each side.
Frustum frustum_from_fov(const FovAngles& fov, double near, double far);

}  // namespace vergence::stereo
