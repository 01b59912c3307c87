#include "runtime/effects/lod.h"

#include <algorithm>
#include <stdexcept>

#include <glm/geometric.hpp>

namespace vergence::runtime {

DistanceLod::DistanceLod(Switch* target, std::vector<double> thresholds, double hysteresis, glm::dvec3 centre)
    : target_(target), thresholds_(std::move(thresholds)), hysteresis_(hysteresis), centre_(centre) {
    if (!target_) throw std::invalid_argument("DistanceLod: null switch");
    if (!std::is_sorted(thresholds_.begin(), thresholds_.end()) || hysteresis_ < 0 || hysteresis_ >= 1)
        throw std::invalid_argument("DistanceLod: thresholds must increase and hysteresis lie in [0, 1)");
}

int DistanceLod::select(double d) {
    const int n = static_cast<int>(thresholds_.size());
    if (level_ < 0) {
        // No level yet: the plain DistanceLOD rule.
        level_ = static_cast<int>(std::upper_bound(thresholds_.begin(), thresholds_.end(), d) - thresholds_.begin());
        return level_;
    }
    while (level_ < n && d > thresholds_[level_] * (1 + hysteresis_)) ++level_;
    while (level_ > 0 && d < thresholds_[level_ - 1] * (1 - hysteresis_)) --level_;
    return level_;
}

void DistanceLod::update_view(const Viewer& viewer) {
    const glm::dvec3 c(world_matrix(*target_) * glm::dvec4(centre_, 1.0));
    target_->set_which(select(glm::length(viewer.eye - c)));
}

}  // namespace vergence::runtime
