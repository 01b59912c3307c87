#include "devices/pose.h"

namespace vergence::devices {

std::string_view pose_origin_name(PoseOrigin o) {
    switch (o) {
        case PoseOrigin::exact: return "exact";
        case PoseOrigin::interpolated: return "interpolated";
        case PoseOrigin::predicted: return "predicted";
        case PoseOrigin::invalid: return "invalid";
    }
    return "?";
}

}  // namespace vergence::devices
