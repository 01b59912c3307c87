// The textbook's last chapter: `sparkler`, a particle system (Reeves) throwing sparks from the
// tip of a stick, and `lod`, spheres under DistanceLOD nodes swinging toward and away from the
// viewer, each level tessellated (and coloured) differently, beside axes with billboarded
// text labels.
#include <cmath>
#include <cstdio>

#include "runtime/effects/billboard.h"
#include "runtime/effects/lod.h"
#include "runtime/effects/particle_effect.h"
#include "runtime/effects/text.h"
#include "runtime/scene/shapes.h"
#include "sims/scenes/demo_scenes.h"
#include "sims/scenes/scene_building.h"
#include "sims/scenes/scene_sounds.h"

namespace vergence::sims {

runtime::EmitterParams sparkler_emitter(std::size_t particles) {
    // Sparks live 0.5 s on average, so the rate for about `particles` alive is twice that
    // per second; they fly out in every direction at 1.8 +- 0.8 units/s, slowed by the air
    // and pulled down, and fade from white-yellow through orange to nothing.
    runtime::EmitterParams e;
    e.position = {0.0f, 0.6f, 0.0f};
    e.lifetime = 0.5;
    e.lifetime_variance = 0.3;
    e.rate = static_cast<double>(particles) / e.lifetime;
    e.rate_variance = 0.2 * e.rate;
    e.speed = 1.8;
    e.speed_variance = 0.8;
    e.spread = M_PI;
    e.size = 0.07;
    e.size_variance = 0.03;
    e.gravity = {0.0f, -4.0f, 0.0f};
    e.drag = 1.2;
    e.birth_color = {1.6f, 1.4f, 0.8f, 1.0f};
    e.death_color = {1.0f, 0.25f, 0.05f, 0.0f};
    e.max_particles = particles * 3 + 100;
    return e;
}

DemoScene build_sparkler_with(std::size_t particles, bool instanced) {
    auto scene = std::make_unique<runtime::Scene>();
    scene->background = {0.015f, 0.015f, 0.03f};
    scene->ambient_light = glm::vec3(0.15f);
    scene->point_lights = {{{0.0f, 0.6f, 0.0f}, {1.0f, 0.7f, 0.35f}, {1.0f, 0.0f, 0.3f}}};
    auto& root = scene->root();
    // The stick: a thin grey cylinder 1.4 long, its middle at (0, -0.1, -0.3) behind the
    // screen, leaning 0.15 rad to the left; the sparks come from its tip.
    runtime::Transform* stick =
        place(root, "stick", glm::rotate(translation(0, -0.1, -0.3), 0.15, glm::dvec3(0, 0, 1)));
    add_shape(*stick, "wire", std::make_shared<const runtime::Mesh>(runtime::make_cylinder(0.025, 1.4, 12)),
              matte({0.35f, 0.35f, 0.38f}));
    runtime::Transform* tip = place(root, "sparks", glm::dmat4(1.0));  // the sparks fly in the world frame
    runtime::EmitterParams e = sparkler_emitter(particles);
    // The tip of the leaning stick: (0, 0.7) turned 0.15 rad about z from its middle.
    e.position = {static_cast<float>(-0.7 * std::sin(0.15)), static_cast<float>(-0.1 + 0.7 * std::cos(0.15)), -0.3f};
    scene->point_lights[0].position = e.position;
    runtime::ParticleLook look;
    look.instanced = instanced;
    runtime::add_particles(*scene, *tip, "sparks", e, 1983, look);
    // Its crackle, fading by OpenAL's clamped inverse distance from 2 units.
    runtime::SceneSound crackle;
    crackle.sound.name = "crackle";
    crackle.sound.samples = crackle_sound();
    crackle.sound.position = glm::dvec3(e.position);
    crackle.sound.model = runtime::DistanceModel::inverse_clamped;
    crackle.sound.reference_distance = 2.0;
    scene->sounds.push_back(crackle);
    DemoScene demo;
    demo.scene = std::move(scene);
    demo.platform.world_units_per_metre = 14.0;  // the sparks' depth fits the parallax budget
    return demo;
}

DemoScene build_sparkler() { return build_sparkler_with(kSparklerParticles); }

DemoScene build_lod() {
    auto scene = std::make_unique<runtime::Scene>();
    scene->background = {0.1f, 0.11f, 0.14f};
    scene->ambient_light = glm::vec3(0.2f);
    scene->directional_lights = {{{-0.3f, -0.6f, -0.7f}, {1.0f, 1.0f, 0.95f}}};
    auto& root = scene->root();
    // Three spheres (radius 0.8) side by side on a transform that swings from 1 to 40 units
    // behind the screen and back every 10 s. Each is a DistanceLOD of four levels: 48 x 24,
    // 16 x 8, 8 x 4 and 4 x 2 slices, green, yellow, orange and red, switching at 12, 20
    // and 30 units from the centre eye (5 % hysteresis). The viewer is 6.5 units in front.
    runtime::Transform* swing = place(root, "swing", glm::dmat4(1.0));
    runtime::Alpha::Params a;
    a.mode = runtime::Alpha::kIncreasing | runtime::Alpha::kDecreasing;
    a.increasing = a.decreasing = 5 * kNanosPerSecond;
    a.increasing_ramp = a.decreasing_ramp = kNanosPerSecond;
    // Along z: the interpolator moves along its axis frame's x, turned onto -z.
    scene->add_behavior(std::make_unique<runtime::PositionInterpolator>(
        runtime::Alpha(a), swing, 1.0, 40.0, glm::rotate(glm::dmat4(1.0), M_PI / 2, glm::dvec3(0, 1, 0))));
    const int tessellation[4][2] = {{48, 24}, {16, 8}, {8, 4}, {4, 2}};
    const glm::vec3 colours[4] = {{0.2f, 0.8f, 0.3f}, {0.9f, 0.85f, 0.2f}, {0.95f, 0.55f, 0.15f}, {0.9f, 0.2f, 0.15f}};
    for (int k = 0; k < 3; ++k) {
        runtime::Transform* at = place(*swing, "sphere " + std::to_string(k + 1), translation(-2.2 + 2.2 * k, 0, 0));
        auto* sw = at->add(std::make_unique<runtime::Switch>("lod " + std::to_string(k + 1), 0));
        for (int level = 0; level < 4; ++level)
            add_shape(*sw, "level " + std::to_string(level),
                      std::make_shared<const runtime::Mesh>(
                          runtime::make_sphere(0.8, tessellation[level][0], tessellation[level][1])),
                      shiny(colours[level]));
        scene->add_view_behavior(std::make_unique<runtime::DistanceLod>(sw, std::vector<double>{12, 20, 30}, 0.05));
    }
    // The textbook's axes, at the lower left, with labels at their ends that turn to face
    // the viewer (about the y axis) and keep 24 pixels per unit on screen.
    runtime::Transform* axes = place(root, "axes", translation(-2.0, -0.8, -1.0));
    const glm::vec3 axis_colour[3] = {{0.9f, 0.3f, 0.3f}, {0.3f, 0.9f, 0.3f}, {0.35f, 0.5f, 1.0f}};
    const glm::dmat4 along[3] = {glm::rotate(glm::dmat4(1.0), -M_PI / 2, glm::dvec3(0, 0, 1)), glm::dmat4(1.0),
                                 glm::rotate(glm::dmat4(1.0), M_PI / 2, glm::dvec3(1, 0, 0))};
    const char* names[3] = {"x", "y", "z"};
    for (int i = 0; i < 3; ++i) {
        runtime::Transform* t = place(*axes, std::string(names[i]) + " axis", along[i] * translation(0, 0.4, 0));
        add_shape(*t, std::string(names[i]) + " axis",
                  std::make_shared<const runtime::Mesh>(runtime::make_cylinder(0.02, 0.8, 8)), matte(axis_colour[i]));
        runtime::LabelStyle style;
        style.color = axis_colour[i];
        style.em = 1.0;
        auto label = runtime::make_label(names[i], style);
        if (!label) {
            std::fprintf(stderr, "vergence: warning: no axis labels: %s\n", label.error().message.c_str());
            break;
        }
        const glm::dvec3 end = glm::dvec3(along[i] * glm::dvec4(0, 1.0, 0, 1));
        runtime::Transform* lt = place(*axes, std::string(names[i]) + " label", translation(end.x, end.y, end.z));
        runtime::add_label(*lt, std::string(names[i]) + " label", *label);
        auto bb = std::make_unique<runtime::Billboard>(lt, end);
        bb->set_screen_size(24);
        scene->add_view_behavior(std::move(bb));
    }
    DemoScene demo;
    demo.scene = std::move(scene);
    demo.platform.world_units_per_metre = 10.0;
    return demo;
}

}  // namespace vergence::sims
