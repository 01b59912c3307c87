// Behaviours that change the scene over time. The interpolators follow Java 3D's: an Alpha
// drives a Transform's matrix, which becomes axis * operation * inverse(axis); rotation is
// about the axis frame's y, position along its x, scale uniform.
#pragma once

#include <glm/mat4x4.hpp>
#include <glm/vec3.hpp>

#include "runtime/animation/alpha.h"
#include "runtime/scene/behavior.h"

namespace vergence::runtime {

class Transform;

class Interpolator : public Behavior {
public:
    Interpolator(const Alpha& alpha, Transform* target, const glm::dmat4& axis);
    void update(Time t) override;
    const Alpha& alpha() const { return alpha_; }

protected:
    virtual glm::dmat4 operation(double alpha) const = 0;

private:
    Alpha alpha_;
    Transform* target_;
    glm::dmat4 axis_, axis_inverse_;
};

// Angle (1 - a) min + a max radians about the axis frame's y.
class RotationInterpolator final : public Interpolator {
public:
    RotationInterpolator(const Alpha& alpha, Transform* target, double min_angle = 0,
                         double max_angle = 6.283185307179586, const glm::dmat4& axis = glm::dmat4(1));

private:
    glm::dmat4 operation(double a) const override;
    double min_, max_;
};

// Translation (1 - a) start + a end along the axis frame's x.
class PositionInterpolator final : public Interpolator {
public:
    PositionInterpolator(const Alpha& alpha, Transform* target, double start = 0, double end = 1,
                         const glm::dmat4& axis = glm::dmat4(1));

private:
    glm::dmat4 operation(double a) const override;
    double start_, end_;
};

// Uniform scale (1 - a) min + a max.
class ScaleInterpolator final : public Interpolator {
public:
    ScaleInterpolator(const Alpha& alpha, Transform* target, double min_scale = 0.1, double max_scale = 1.0,
                      const glm::dmat4& axis = glm::dmat4(1));

private:
    glm::dmat4 operation(double a) const override;
    double min_, max_;
};

}  // namespace vergence::runtime
