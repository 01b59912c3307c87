// A simulated head tracker: the pose as a pure function of time, with exact velocities, so
// that a run with a VirtualClock is reproducible and prediction can be checked analytically.
// Motion times count from the tracker's epoch; keyframe times are on the timeline.
#pragma once

#include <optional>
#include <vector>

#include <glm/gtc/quaternion.hpp>
#include <glm/vec3.hpp>

#include "base/result.h"
#include "devices/pose.h"

namespace vergence::sims {

// Circles `centre` at `radius` in the plane normal to `axis`, looking at `look_at` with y up
// (unless the head looks straight up or down). With the default vertical axis the circle is
// horizontal and starts at centre + (0, 0, radius), going anticlockwise seen from above;
// with axis +z it lies parallel to a screen and starts at the top, going anticlockwise as a
// viewer in front sees it.
struct OrbitMotion {
    glm::dvec3 centre{0.0};
    glm::dvec3 axis{0.0, 1.0, 0.0};
    double radius_m = 0.65;
    double period_s = 40.0;
    double phase_rad = 0.0;
    std::optional<glm::dvec3> look_at;  // default: the centre
};

// Sways around `base`: x = A sin(wt), y = A/2 sin(2wt), with yaw Y sin(wt) and pitch
// P sin(1.5wt), w = 2 pi frequency.
struct WobbleMotion {
    glm::dvec3 base{0.0, 0.0, 0.65};
    double amplitude_m = 0.02;
    double frequency_hz = 0.25;
    double yaw_rad = 0.05;
    double pitch_rad = 0.03;
};

struct Keyframe {
    Time t = 0;
    glm::dvec3 position{0.0};
    glm::dquat orientation{1.0, 0.0, 0.0, 0.0};
};

class SimulatedTracker final : public devices::PoseSource {
public:
    static SimulatedTracker still(const glm::dvec3& position, const glm::dquat& orientation = glm::dquat(1, 0, 0, 0));
    static SimulatedTracker orbit(const OrbitMotion& m);
    static SimulatedTracker wobble(const WobbleMotion& m);
    // A keyframed path: positions interpolate linearly, orientations by slerp; before the
    // first and after the last key the pose holds. Keys must have increasing times.
    static Result<SimulatedTracker> path(std::vector<Keyframe> keys);

    devices::PoseSample at(Time t) const override;
    // The timeline time at which the motion starts (its t = 0); default 0.
    void set_epoch(Time epoch) { epoch_ = epoch; }

private:
    enum class Kind { still, orbit, wobble, path };
    SimulatedTracker() = default;
    devices::Pose orbit_pose(double t) const;
    devices::Pose wobble_pose(double t) const;
    devices::Pose path_pose(Time t) const;

    Kind kind_ = Kind::still;
    Keyframe still_;
    OrbitMotion orbit_;
    WobbleMotion wobble_;
    std::vector<Keyframe> keys_;
    Time epoch_ = 0;
};

}  // namespace vergence::sims
