#include "runtime/animation/interpolators.h"

#include <stdexcept>

#include <glm/gtc/matrix_transform.hpp>

#include "runtime/scene/node.h"

namespace vergence::runtime {

Interpolator::Interpolator(const Alpha& alpha, Transform* target, const glm::dmat4& axis)
    : alpha_(alpha), target_(target), axis_(axis), axis_inverse_(glm::inverse(axis)) {
    if (!target_) throw std::invalid_argument("Interpolator: null target");
}

void Interpolator::update(Time t) { target_->set_matrix(axis_ * operation(alpha_.value(t)) * axis_inverse_); }

RotationInterpolator::RotationInterpolator(const Alpha& alpha, Transform* target, double min_angle, double max_angle,
                                           const glm::dmat4& axis)
    : Interpolator(alpha, target, axis), min_(min_angle), max_(max_angle) {}

glm::dmat4 RotationInterpolator::operation(double a) const {
    return glm::rotate(glm::dmat4(1.0), (1 - a) * min_ + a * max_, glm::dvec3(0, 1, 0));
}

PositionInterpolator::PositionInterpolator(const Alpha& alpha, Transform* target, double start, double end,
                                           const glm::dmat4& axis)
    : Interpolator(alpha, target, axis), start_(start), end_(end) {}

glm::dmat4 PositionInterpolator::operation(double a) const {
    return glm::translate(glm::dmat4(1.0), glm::dvec3((1 - a) * start_ + a * end_, 0, 0));
}

ScaleInterpolator::ScaleInterpolator(const Alpha& alpha, Transform* target, double min_scale, double max_scale,
                                     const glm::dmat4& axis)
    : Interpolator(alpha, target, axis), min_(min_scale), max_(max_scale) {}

glm::dmat4 ScaleInterpolator::operation(double a) const {
    return glm::scale(glm::dmat4(1.0), glm::dvec3((1 - a) * min_ + a * max_));
}

}  // namespace vergence::runtime
