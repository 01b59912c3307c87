#include "devices/pose_history.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <glm/geometric.hpp>

namespace vergence::devices {

Pose predict(const Pose& p, double dt) {
    Pose out = p;
    if (p.validity & kLinearVelocityValid) out.position = p.position + p.linear_velocity * dt;
    if (p.validity & kAngularVelocityValid) {
        // q * exp(w dt / 2): a rotation by |w| dt about w, in the body frame.
        const double angle = glm::length(p.angular_velocity) * dt;
        if (angle > 0) {
            const glm::dquat step = glm::angleAxis(angle, glm::normalize(p.angular_velocity));
            out.orientation = glm::normalize(p.orientation * step);
        }
    }
    return out;
}

Pose interpolate(const Pose& a, const Pose& b, double u) {
    Pose out;
    out.validity = a.validity & b.validity;
    out.position = glm::mix(a.position, b.position, u);
    glm::dquat qb = b.orientation;
    if (glm::dot(a.orientation, qb) < 0) qb = -qb;
    out.orientation = glm::normalize(glm::slerp(a.orientation, qb, u));
    out.linear_velocity = glm::mix(a.linear_velocity, b.linear_velocity, u);
    out.angular_velocity = glm::mix(a.angular_velocity, b.angular_velocity, u);
    return out;
}

PoseHistory::PoseHistory(std::size_t capacity, Duration prediction_horizon)
    : ring_(std::max<std::size_t>(capacity, 2)), horizon_(prediction_horizon) {}

const PoseHistory::Entry& PoseHistory::entry(std::size_t i) const { return ring_[(start_ + i) % ring_.size()]; }

Time PoseHistory::oldest() const {
    if (!count_) throw std::logic_error("PoseHistory::oldest: empty");
    return entry(0).t;
}

Time PoseHistory::newest() const {
    if (!count_) throw std::logic_error("PoseHistory::newest: empty");
    return entry(count_ - 1).t;
}

bool PoseHistory::add(Time t, const Pose& pose) {
    if (count_ && t < newest()) return false;
    if (count_ && t == newest()) {
        ring_[(start_ + count_ - 1) % ring_.size()] = {t, pose};
        return true;
    }
    if (count_ == ring_.size()) {
        start_ = (start_ + 1) % ring_.size();
        --count_;
    }
    ring_[(start_ + count_) % ring_.size()] = {t, pose};
    ++count_;
    return true;
}

PoseSample PoseHistory::at(Time t) const {
    PoseSample s;
    s.time = t;
    if (!count_ || t < entry(0).t) return s;  // invalid
    const Entry& last = entry(count_ - 1);
    if (t >= last.t) {
        if (t == last.t) {
            s.pose = last.pose;
            s.origin = PoseOrigin::exact;
            return s;
        }
        const Duration dt = std::min(t - last.t, horizon_);
        s.pose = predict(last.pose, to_seconds(dt));
        s.origin = PoseOrigin::predicted;
        return s;
    }
    // Binary search for the first sample later than t.
    std::size_t lo = 0, hi = count_ - 1;
    while (lo < hi) {
        const std::size_t mid = (lo + hi) / 2;
        if (entry(mid).t <= t) lo = mid + 1;
        else hi = mid;
    }
    const Entry& b = entry(lo);
    const Entry& a = entry(lo - 1);
    if (a.t == t) {
        s.pose = a.pose;
        s.origin = PoseOrigin::exact;
        return s;
    }
    s.pose = interpolate(a.pose, b.pose, static_cast<double>(t - a.t) / static_cast<double>(b.t - a.t));
    s.origin = PoseOrigin::interpolated;
    return s;
}

}  // namespace vergence::devices
