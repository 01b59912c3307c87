// Pick rays from a screen (Java 3D's PickCanvas): from the centre eye through the cursor's
// point on the physical screen, so the same object is picked whatever the stereo output
// mode shows; with a tolerance in pixels, a cone around that ray.
#pragma once

#include <glm/vec2.hpp>

#include "interaction/pick_world.h"
#include "runtime/view_platform.h"
#include "stereo/output_mode.h"
#include "stereo/rig.h"

namespace vergence::interaction {

// The point on the physical screen (u right, v up, both 0..1) that a window pixel shows in
// an output mode: side-by-side and top-bottom windows show the screen twice, once per eye.
glm::dvec2 screen_point(stereo::OutputMode mode, stereo::Extent window, glm::dvec2 pixel);

// The world ray from the centre eye (tracking space, metres) through screen point uv.
Ray mouse_ray(const stereo::Screen& screen, const glm::dvec3& centre_eye, glm::dvec2 uv,
              const runtime::ViewPlatform& platform);

// Picks along the ray, and where it misses, along eight rays on a cone of `half_angle`
// radians around it (a tolerance of a few pixels at the screen): the nearest of those hits.
std::vector<PickHit> pick_cone(PickWorld& world, const Ray& ray, double half_angle, const PickOptions& options = {});

}  // namespace vergence::interaction
