#include "stereo/frustum.h"

#include <cmath>

namespace vergence::stereo {

glm::dmat4 projection_matrix(const Frustum& f) {
    const double w = f.right - f.left, h = f.top - f.bottom, d = f.far - f.near;
    glm::dmat4 m(0.0);  // glm is column-major: m[column][row]
    m[0][0] = 2.0 * f.near / w;
    m[1][1] = 2.0 * f.near / h;
    m[2][0] = (f.right + f.left) / w;
    m[2][1] = (f.top + f.bottom) / h;
    m[2][2] = -(f.far + f.near) / d;
    m[2][3] = -1.0;
    m[3][2] = -2.0 * f.far * f.near / d;
    return m;
}

Frustum frustum_from_fov(const FovAngles& fov, double near, double far) {
    return {near * std::tan(fov.left),
            near * std::tan(fov.right),
            near * std::tan(fov.down),
            near * std::tan(fov.up),
            near,
            far};
}

}  // namespace vergence::stereo
