// Level of detail (Java 3D's DistanceLOD): a switch shows child i of n + 1 when the centre
// eye's distance to the LOD's centre lies between thresholds i - 1 and i (world units,
// increasing). Both eyes see the level the centre eye chose. Hysteresis keeps a level until
// the distance is past its threshold by a fraction: a level changes to the coarser one
// beyond threshold * (1 + h) and back to the finer one below threshold * (1 - h), so a
// viewer standing at a threshold does not see it pop.
#pragma once

#include <vector>

#include <glm/vec3.hpp>

#include "runtime/animation/interpolators.h"
#include "runtime/scene/node.h"

namespace vergence::runtime {

class DistanceLod final : public ViewBehavior {
public:
    // `centre` in the switch's own coordinates; thresholds must increase.
    DistanceLod(Switch* target, std::vector<double> thresholds, double hysteresis = 0.05,
                glm::dvec3 centre = glm::dvec3(0.0));
    void update_view(const Viewer& viewer) override;
    // The level for a distance, given the current one (none yet: -1): what update_view sets.
    int select(double distance);
    int level() const { return level_; }

private:
    Switch* target_;
    std::vector<double> thresholds_;
    double hysteresis_;
    glm::dvec3 centre_;
    int level_ = -1;
};

}  // namespace vergence::runtime
