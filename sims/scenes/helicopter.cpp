// The textbook's helicopter scene (Klawonn, "Introduction to Computer Graphics", chapter on
// scene graphs): a helicopter built from elementary objects, its rotors turned by rotation
// interpolators, hovering over a helipad among trees on a ground plane. Scene units are
// metres of the model world.
#include <cmath>
#include <numbers>

#include "runtime/scene/shapes.h"
#include "sims/scenes/demo_scenes.h"
#include "sims/scenes/scene_building.h"
#include "sims/scenes/scene_sounds.h"

namespace vergence::sims {
namespace {

using runtime::Alpha;
using runtime::Material;
using runtime::Mesh;

constexpr double kPi = std::numbers::pi;

std::shared_ptr<const Mesh> share(Mesh m) { return std::make_shared<const Mesh>(std::move(m)); }

void add_trees(runtime::Group& root) {
    const auto trunk = share(runtime::make_cylinder(0.18, 1.2, 12));
    const auto crown = share(runtime::make_cone(1.0, 2.6, 20));
    const Material bark = matte({0.30f, 0.18f, 0.08f});
    const Material leaves = matte({0.06f, 0.28f, 0.07f});
    // Two rings of trees around the helipad, deterministic sizes from a small LCG.
    unsigned seed = 12345;
    auto next = [&seed] {
        seed = seed * 1103515245u + 12345u;
        return static_cast<double>((seed >> 16) & 0x7fff) / 32767.0;
    };
    int n = 0;
    for (int ring = 0; ring < 2; ++ring) {
        const int count = ring == 0 ? 7 : 10;
        const double radius = ring == 0 ? 7.0 : 11.5;
        for (int i = 0; i < count; ++i) {
            const double a = 2 * kPi * (i + 0.5 * ring) / count + 0.3 * next();
            const double r = radius + 1.5 * (next() - 0.5);
            const double s = 0.8 + 0.5 * next();
            const double x = r * std::sin(a), z = -r * std::cos(a);
            if (z > -1.0) continue;  // keep the viewer's side open, like a stage
            auto* tree = place(root, "tree" + std::to_string(n++),
                               translation(x, 0, z) * glm::scale(glm::dmat4(1.0), glm::dvec3(s)));
            add_shape(*place(*tree, "trunk", translation(0, 0.6, 0)), "trunk", trunk, bark);
            auto* top = place(*tree, "crown", translation(0, 1.2 + 1.3 - 0.1, 0));
            add_shape(*top, "leaves", crown, leaves);
        }
    }
}

void add_helicopter(runtime::Scene& scene, runtime::Group& root) {
    const Material body = shiny({0.75f, 0.08f, 0.05f});
    const Material glass = shiny({0.05f, 0.10f, 0.22f}, 96.0f);
    const Material metal = shiny({0.35f, 0.35f, 0.38f});
    const Material blade = matte({0.08f, 0.08f, 0.09f});

    // Hovering: up and down between 2.2 and 2.9 m with eased ramps (an Alpha with both
    // ramps), along the y axis (the interpolator moves along its axis frame's x).
    auto* hover = place(root, "helicopter", translation(0, 2.5, 0));
    {
        Alpha::Params p;
        p.mode = Alpha::kIncreasing | Alpha::kDecreasing;
        p.increasing = 3 * kNanosPerSecond;
        p.increasing_ramp = kNanosPerSecond;
        p.decreasing = 3 * kNanosPerSecond;
        p.decreasing_ramp = kNanosPerSecond;
        const glm::dmat4 x_to_y = glm::rotate(glm::dmat4(1.0), kPi / 2, glm::dvec3(0, 0, 1));
        scene.add_behavior(std::make_unique<runtime::PositionInterpolator>(Alpha(p), hover, 2.2, 2.9, x_to_y));
    }
    auto* heli = place(*hover, "airframe", glm::dmat4(1.0));
    // Its sound moves with it; Java 3D's distance-gain table (world units).
    runtime::SceneSound noise;
    noise.sound.name = "rotor";
    noise.sound.samples = rotor_sound();
    noise.sound.position = {0, 1.0, 0};
    noise.sound.distance_gain = {{5, 1.0}, {30, 0.5}, {80, 0.1}, {150, 0.0}};
    noise.at = heli;
    scene.sounds.push_back(noise);

    auto* cabin = place(*heli, "cabin", glm::scale(glm::dmat4(1.0), glm::dvec3(1.35, 1.0, 0.95)));
    add_shape(*cabin, "cabin", share(runtime::make_sphere(1.0, 32, 16)), body);
    add_shape(*place(*heli, "window", translation(0.75, 0.25, 0)), "window", share(runtime::make_sphere(0.62, 24, 12)),
              glass);

    const glm::dmat4 along_x = glm::rotate(glm::dmat4(1.0), kPi / 2, glm::dvec3(0, 0, 1));
    add_shape(*place(*heli, "tail", translation(-2.6, 0.25, 0) * along_x), "boom",
              share(runtime::make_cylinder(0.17, 3.6, 16)), body);
    add_shape(*place(*heli, "fin", translation(-4.3, 0.65, 0)), "fin", share(runtime::make_box(0.3, 0.5, 0.04)), body);

    add_shape(*place(*heli, "mast", translation(0, 1.15, 0)), "mast", share(runtime::make_cylinder(0.09, 0.5, 12)),
              metal);

    // Main rotor: two crossed blades turning about y once every 1.5 s.
    auto* rotor = place(*heli, "main rotor", translation(0, 1.42, 0));
    auto* spin = place(*rotor, "main rotor spin", glm::dmat4(1.0));
    scene.add_behavior(std::make_unique<runtime::RotationInterpolator>(Alpha(-1, 3 * kNanosPerSecond / 2), spin));
    const auto blade_mesh = share(runtime::make_box(3.2, 0.025, 0.14));
    add_shape(*spin, "blade a", blade_mesh, blade);
    add_shape(*place(*spin, "blade b frame", glm::rotate(glm::dmat4(1.0), kPi / 2, glm::dvec3(0, 1, 0))), "blade b",
              blade_mesh, blade);
    add_shape(*spin, "hub", share(runtime::make_cylinder(0.16, 0.12, 12)), metal);

    // Tail rotor: turning about z (the interpolator's axis frame maps its y onto z).
    auto* tail_rotor = place(*heli, "tail rotor", translation(-4.3, 0.55, 0.1));
    auto* tail_spin = place(*tail_rotor, "tail rotor spin", glm::dmat4(1.0));
    const glm::dmat4 y_to_z = glm::rotate(glm::dmat4(1.0), kPi / 2, glm::dvec3(1, 0, 0));
    scene.add_behavior(std::make_unique<runtime::RotationInterpolator>(Alpha(-1, kNanosPerSecond / 2), tail_spin, 0.0,
                                                                       2 * kPi, y_to_z));
    const auto tail_blade = share(runtime::make_box(0.55, 0.05, 0.015));
    add_shape(*tail_spin, "tail blade a", tail_blade, blade);
    add_shape(*place(*tail_spin, "tail blade b frame", glm::rotate(glm::dmat4(1.0), kPi / 2, glm::dvec3(0, 0, 1))),
              "tail blade b", tail_blade, blade);

    // Landing skids on four struts.
    const auto skid = share(runtime::make_cylinder(0.06, 3.0, 12));
    const auto strut = share(runtime::make_cylinder(0.045, 0.55, 8));
    for (int side = -1; side <= 1; side += 2) {
        add_shape(*place(*heli, "skid", translation(0.1, -1.15, 0.7 * side) * along_x), "skid", skid, metal);
        for (int fore = -1; fore <= 1; fore += 2)
            add_shape(*place(*heli, "strut", translation(0.7 * fore, -0.9, 0.62 * side)), "strut", strut, metal);
    }

    // A red beacon on the fin, a shape that glows and a point light that colours its
    // surroundings.
    Material beacon = matte({0.2f, 0.0f, 0.0f});
    beacon.emissive = {1.0f, 0.1f, 0.05f};
    add_shape(*place(*heli, "beacon", translation(-4.3, 1.2, 0)), "beacon", share(runtime::make_sphere(0.1, 12, 6)),
              beacon);
}

}  // namespace

DemoScene build_helicopter() {
    auto scene = std::make_unique<runtime::Scene>();
    auto& root = scene->root();
    scene->background = {0.32f, 0.52f, 0.82f};
    scene->ambient_light = {0.28f, 0.28f, 0.30f};
    scene->directional_lights = {{{-0.4f, -1.0f, -0.35f}, {1.0f, 0.96f, 0.88f}},
                                 {{0.6f, -0.3f, 0.5f}, {0.18f, 0.20f, 0.26f}}};
    scene->point_lights = {{{-4.3f, 3.7f, 0.0f}, {0.9f, 0.1f, 0.05f}, {1.0f, 0.0f, 0.6f}}};

    add_shape(*place(root, "ground", translation(0, -0.05, 0)), "ground", share(runtime::make_box(16, 0.05, 16)),
              matte({0.16f, 0.36f, 0.10f}));
    add_shape(*place(root, "helipad", translation(0, 0.02, 0)), "helipad", share(runtime::make_cylinder(2.9, 0.04, 48)),
              matte({0.30f, 0.30f, 0.32f}));
    add_shape(*place(root, "helipad ring", translation(0, 0.05, 0)), "ring",
              share(runtime::make_torus(2.6, 0.12, 64, 12)), matte({0.85f, 0.85f, 0.80f}));
    add_trees(root);
    add_helicopter(*scene, root);

    DemoScene demo;
    demo.scene = std::move(scene);
    // A 1:24 model seen through the desk screen from slightly above: the screen plane cuts
    // the scene 3 m in front of the helicopter, so most of it lies behind the screen and the
    // parallax budget leaves room for depth.
    demo.platform.origin = {0.0, 2.4, 3.0};
    demo.platform.orientation = glm::angleAxis(-16.0 * kPi / 180.0, glm::dvec3(1, 0, 0));
    demo.platform.world_units_per_metre = 24.0;
    return demo;
}

}  // namespace vergence::sims
