// Billboards (Java 3D's Billboard): a behaviour that turns a transform so that its +z axis
// faces the centre eye, either rotating about an axis (in the parent's coordinates; the
// default, y: a tree or a label that stays upright) or about its origin (then its +y follows
// the viewer's up). Optionally it also scales the transform so that one of its units spans a
// constant number of pixels whatever the distance (a label that stays readable).
#pragma once

#include <optional>

#include <glm/vec3.hpp>

#include "runtime/animation/interpolators.h"
#include "runtime/scene/node.h"

namespace vergence::runtime {

class Billboard final : public ViewBehavior {
public:
    enum class Mode { rotate_about_axis, rotate_about_point };
    // The transform is placed at `position` (parent coordinates) and turned there.
    Billboard(Transform* target, glm::dvec3 position, Mode mode = Mode::rotate_about_axis,
              glm::dvec3 axis = glm::dvec3(0, 1, 0));
    // One unit of the target spans `pixels` on the eye images (none: its own size).
    void set_screen_size(std::optional<double> pixels) { pixels_ = pixels; }
    void update_view(const Viewer& viewer) override;

private:
    Transform* target_;
    glm::dvec3 position_;
    Mode mode_;
    glm::dvec3 axis_;
    std::optional<double> pixels_;
};

}  // namespace vergence::runtime
