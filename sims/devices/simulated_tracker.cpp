#include "sims/devices/simulated_tracker.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace vergence::sims {
namespace {

constexpr double kTau = 2.0 * std::numbers::pi;

glm::dquat about_y(double a) { return glm::angleAxis(a, glm::dvec3(0, 1, 0)); }
glm::dquat about_x(double a) { return glm::angleAxis(a, glm::dvec3(1, 0, 0)); }

// q = Ry(yaw) Rx(pitch): a head turned by yaw and then tilted by pitch, y up. Its body rate:
// the yaw rate about world y seen from the pitched head, plus the pitch rate about body x:
// (pitch', yaw' cos(pitch), -yaw' sin(pitch)).
void set_yaw_pitch(double yaw, double pitch, double yaw_rate, double pitch_rate, devices::Pose& p) {
    p.orientation = about_y(yaw) * about_x(pitch);
    p.angular_velocity = {pitch_rate, yaw_rate * std::cos(pitch), -yaw_rate * std::sin(pitch)};
}

// The head looking along the unit vector f, whose rate of change is df: yaw = atan2(-f.x,
// -f.z) and pitch = asin(f.y), differentiated.
void look_along(const glm::dvec3& f, const glm::dvec3& df, devices::Pose& p) {
    const double h2 = f.x * f.x + f.z * f.z;
    const double yaw_rate = h2 > 1e-18 ? (f.z * df.x - f.x * df.z) / h2 : 0.0;
    const double pitch_rate = h2 > 1e-18 ? df.y / std::sqrt(h2) : 0.0;
    set_yaw_pitch(std::atan2(-f.x, -f.z), std::asin(std::clamp(f.y, -1.0, 1.0)), yaw_rate, pitch_rate, p);
}

}  // namespace

SimulatedTracker SimulatedTracker::still(const glm::dvec3& position, const glm::dquat& orientation) {
    SimulatedTracker s;
    s.kind_ = Kind::still;
    s.still_ = {0, position, glm::normalize(orientation)};
    return s;
}

SimulatedTracker SimulatedTracker::orbit(const OrbitMotion& m) {
    SimulatedTracker s;
    s.kind_ = Kind::orbit;
    s.orbit_ = m;
    return s;
}

SimulatedTracker SimulatedTracker::wobble(const WobbleMotion& m) {
    SimulatedTracker s;
    s.kind_ = Kind::wobble;
    s.wobble_ = m;
    return s;
}

Result<SimulatedTracker> SimulatedTracker::path(std::vector<Keyframe> keys) {
    if (keys.empty()) return Error{"keyframed path: no keys"};
    for (std::size_t i = 1; i < keys.size(); ++i)
        if (keys[i].t <= keys[i - 1].t)
            return Error{"keyframed path: key " + std::to_string(i) + " is not later than key " +
                         std::to_string(i - 1)};
    for (auto& k : keys) k.orientation = glm::normalize(k.orientation);
    SimulatedTracker s;
    s.kind_ = Kind::path;
    s.keys_ = std::move(keys);
    return s;
}

devices::Pose SimulatedTracker::orbit_pose(double t) const {
    const OrbitMotion& m = orbit_;
    const glm::dvec3 a = glm::normalize(m.axis);
    // In-plane basis: e2 towards +z (or +y when the axis is z), e1 = a x e2.
    glm::dvec3 e2 = glm::dvec3(0, 0, 1) - a.z * a;
    if (glm::length(e2) < 1e-9) e2 = glm::dvec3(0, 1, 0) - a.y * a;
    e2 = glm::normalize(e2);
    const glm::dvec3 e1 = glm::cross(a, e2);
    const double w = kTau / m.period_s, th = m.phase_rad + w * t;
    devices::Pose p;
    p.position = m.centre + m.radius_m * (std::sin(th) * e1 + std::cos(th) * e2);
    p.linear_velocity = m.radius_m * w * (std::cos(th) * e1 - std::sin(th) * e2);
    // Looking at the target: f = d / |d| with d = target - position, so
    // df/dt = (d' - f (f . d')) / |d| and d' = -velocity.
    const glm::dvec3 d = m.look_at.value_or(m.centre) - p.position;
    const double len = glm::length(d);
    const glm::dvec3 f = d / len, dd = -p.linear_velocity;
    look_along(f, (dd - f * glm::dot(f, dd)) / len, p);
    return p;
}

devices::Pose SimulatedTracker::wobble_pose(double t) const {
    const WobbleMotion& m = wobble_;
    const double w = kTau * m.frequency_hz;
    const double yaw = m.yaw_rad * std::sin(w * t), yaw_rate = m.yaw_rad * w * std::cos(w * t);
    const double pitch = m.pitch_rad * std::sin(1.5 * w * t);
    const double pitch_rate = m.pitch_rad * 1.5 * w * std::cos(1.5 * w * t);
    devices::Pose p;
    p.position = m.base + glm::dvec3(m.amplitude_m * std::sin(w * t), 0.5 * m.amplitude_m * std::sin(2 * w * t), 0);
    p.linear_velocity = {m.amplitude_m * w * std::cos(w * t), m.amplitude_m * w * std::cos(2 * w * t), 0};
    set_yaw_pitch(yaw, pitch, yaw_rate, pitch_rate, p);
    return p;
}

devices::Pose SimulatedTracker::path_pose(Time t) const {
    devices::Pose p;
    const Keyframe* hold = t <= keys_.front().t ? &keys_.front() : t >= keys_.back().t ? &keys_.back() : nullptr;
    if (hold) {
        p.position = hold->position;
        p.orientation = hold->orientation;
        return p;
    }
    const auto it = std::upper_bound(keys_.begin(), keys_.end(), t, [](Time v, const Keyframe& k) { return v < k.t; });
    const Keyframe& b = *it;
    const Keyframe& a = *(it - 1);
    const double span = to_seconds(b.t - a.t);
    const double u = to_seconds(t - a.t) / span;
    glm::dquat qb = b.orientation;
    if (glm::dot(a.orientation, qb) < 0) qb = -qb;  // the short way round
    p.position = glm::mix(a.position, b.position, u);
    p.orientation = glm::slerp(a.orientation, qb, u);
    p.linear_velocity = (b.position - a.position) / span;
    // Constant body rate over the segment: log(a^-1 b) spread over its duration.
    const glm::dquat rel = glm::inverse(a.orientation) * qb;
    const double angle = 2.0 * std::atan2(glm::length(glm::dvec3(rel.x, rel.y, rel.z)), rel.w);
    const glm::dvec3 axis = glm::length(glm::dvec3(rel.x, rel.y, rel.z)) > 1e-15
                                ? glm::normalize(glm::dvec3(rel.x, rel.y, rel.z))
                                : glm::dvec3(0.0);
    p.angular_velocity = axis * (angle / span);
    return p;
}

devices::PoseSample SimulatedTracker::at(Time t) const {
    devices::PoseSample s;
    s.time = t;
    s.origin = devices::PoseOrigin::exact;
    switch (kind_) {
        case Kind::still:
            s.pose.position = still_.position;
            s.pose.orientation = still_.orientation;
            break;
        case Kind::orbit: s.pose = orbit_pose(to_seconds(t - epoch_)); break;
        case Kind::wobble: s.pose = wobble_pose(to_seconds(t - epoch_)); break;
        case Kind::path: s.pose = path_pose(t); break;
    }
    s.pose.validity = devices::kPoseAllValid;
    return s;
}

}  // namespace vergence::sims
