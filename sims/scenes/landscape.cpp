// The textbook's function surface z = x sin(7x) cos(4y) over [-1, 1]^2, coloured by height,
// under exponential-squared fog (linear and exponential with the same colour, and none, by
// `--fog` or the F key).
#include <algorithm>
#include <cmath>
#include <numbers>

#include "runtime/scene/shapes.h"
#include "sims/scenes/demo_scenes.h"
#include "sims/scenes/scene_building.h"

namespace vergence::sims {
namespace {

glm::vec4 height_color(double z) {
    // z in [-1, 1]: deep blue through green and brown to snow.
    const float t = static_cast<float>(std::clamp((z + 1.0) / 2.0, 0.0, 1.0));
    const glm::vec3 stops[4] = {
        {0.02f, 0.08f, 0.30f}, {0.08f, 0.35f, 0.08f}, {0.35f, 0.20f, 0.08f}, {0.90f, 0.90f, 0.92f}};
    const float s = t * 3.0f;
    const int i = std::min(2, static_cast<int>(s));
    return glm::vec4(glm::mix(stops[i], stops[i + 1], s - static_cast<float>(i)), 1.0f);
}

}  // namespace

DemoScene build_landscape() {
    auto scene = std::make_unique<runtime::Scene>();
    const glm::vec3 haze{0.55f, 0.60f, 0.66f};
    scene->background = haze;
    scene->ambient_light = glm::vec3(0.30f);
    scene->directional_lights = {{{-0.5f, -1.0f, -0.3f}, {0.95f, 0.92f, 0.85f}}};
    scene->fog.mode = runtime::FogMode::exp2;
    scene->fog.color = haze;
    scene->fog.density = 0.035f;
    scene->fog.start = 8.0f;  // linear: clear to 8 units from the eye, all fog at 45
    scene->fog.end = 45.0f;

    runtime::FunctionSurface s;
    s.f = [](double x, double y) { return x * std::sin(7 * x) * std::cos(4 * y); };
    s.gradient = [](double x, double y) {
        return glm::dvec2(std::sin(7 * x) * std::cos(4 * y) + 7 * x * std::cos(7 * x) * std::cos(4 * y),
                          -4 * x * std::sin(7 * x) * std::sin(4 * y));
    };
    s.nx = s.ny = 96;
    s.color = height_color;
    runtime::Material m;
    m.vertex_color = true;
    m.two_sided = true;
    m.specular = glm::vec3(0.08f);
    m.shininess = 16.0f;
    // The surface has z up; the scene has y up: rotate -90 degrees about x, so that
    // (x, y, z) -> (x, z, -y), after scaling the unit square to 12 m and heights to 2 m.
    const glm::dmat4 to_world = glm::rotate(glm::dmat4(1.0), -std::numbers::pi / 2, glm::dvec3(1, 0, 0)) *
                                glm::scale(glm::dmat4(1.0), glm::dvec3(6.0, 6.0, 2.0));
    add_shape(*place(scene->root(), "surface", to_world), "surface",
              std::make_shared<const runtime::Mesh>(runtime::make_function_surface(s)), m);

    DemoScene demo;
    demo.scene = std::move(scene);
    // Seen from above at 35 degrees, the screen plane through the surface's front half.
    demo.platform.origin = {0.0, 1.0, 2.0};
    demo.platform.orientation = glm::angleAxis(-35.0 * std::numbers::pi / 180.0, glm::dvec3(1, 0, 0));
    demo.platform.world_units_per_metre = 24.0;
    return demo;
}

}  // namespace vergence::sims
