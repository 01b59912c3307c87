// The textbook's dynamic surfaces: a sphere morphing into a cube and back (Morph, driven by
// an Alpha), and an arm whose skeleton of three bones bends a cylinder skin; and any glTF
// model, animated.
#include <cmath>
#include <numbers>

#include "runtime/dynamic/morph.h"
#include "runtime/gltf/gltf_scene.h"
#include "runtime/scene/shapes.h"
#include "sims/scenes/demo_scenes.h"
#include "sims/scenes/scene_building.h"

namespace vergence::sims {
namespace {

constexpr double kPi = std::numbers::pi;

void light(runtime::Scene& s, glm::vec3 background) {
    s.background = background;
    s.ambient_light = glm::vec3(0.25f);
    s.directional_lights = {{{-0.4f, -0.8f, -0.5f}, {1.0f, 0.97f, 0.9f}}, {{0.7f, 0.2f, 0.4f}, {0.25f, 0.27f, 0.32f}}};
}

// A sphere, and the same vertices pushed out onto the cube around it: one-to-one points,
// the same triangles. Colours go from blue to orange.
std::pair<runtime::Mesh, runtime::Mesh> sphere_and_cube() {
    runtime::Mesh sphere = runtime::make_sphere(1.0, 48, 24);
    runtime::Mesh cube = sphere;
    for (std::size_t i = 0; i < cube.vertices.size(); ++i) {
        runtime::Vertex& v = cube.vertices[i];
        const glm::vec3 p = v.position, a = glm::abs(p);
        const float m = std::max({a.x, a.y, a.z});
        v.position = m > 0 ? p / m * 0.8f : p;
        // The face normal of the cube face the point lands on.
        v.normal = a.x >= a.y && a.x >= a.z ? glm::vec3(p.x > 0 ? 1 : -1, 0, 0)
                   : a.y >= a.z             ? glm::vec3(0, p.y > 0 ? 1 : -1, 0)
                                            : glm::vec3(0, 0, p.z > 0 ? 1 : -1);
        v.color = {0.95f, 0.55f, 0.15f, 1.0f};
        sphere.vertices[i].color = {0.20f, 0.45f, 0.95f, 1.0f};
    }
    return {std::move(sphere), std::move(cube)};
}

// A GltfModel made in code: an arm of three bones along +y (shoulder, elbow, wrist, 1 unit
// apart) under a cylinder skin of radius 0.18, each ring weighted between its two nearest
// joints; the elbow bends up to 100 degrees and the shoulder swings, over 4 s.
std::shared_ptr<runtime::GltfModel> arm_model() {
    auto m = std::make_shared<runtime::GltfModel>();
    m->nodes.resize(4);
    m->nodes[0].name = "shoulder";
    m->nodes[0].children = {1};
    m->nodes[1].name = "elbow";
    m->nodes[1].parent = 0;
    m->nodes[1].translation = {0, 1, 0};
    m->nodes[1].children = {2};
    m->nodes[2].name = "wrist";
    m->nodes[2].parent = 1;
    m->nodes[2].translation = {0, 1, 0};
    m->nodes[3].name = "skin";
    m->nodes[3].mesh = 0;
    m->nodes[3].skin = 0;
    m->roots = {0, 3};
    runtime::GltfSkin skin;
    skin.joints = {0, 1, 2};
    for (int j = 0; j < 3; ++j)
        skin.inverse_bind.push_back(glm::translate(glm::mat4(1.0f), glm::vec3(0, -static_cast<float>(j), 0)));
    m->skins.push_back(skin);
    runtime::GltfPrimitive p;
    const int rings = 25, around = 24;
    p.skin.joints.resize(1);
    p.skin.weights.resize(1);
    for (int r = 0; r < rings; ++r) {
        const float y = 2.4f * static_cast<float>(r) / static_cast<float>(rings - 1);
        // Weight between joint floor(y) and the next, smoothed around each joint.
        const int j = std::min(1, static_cast<int>(y));
        const float f = std::clamp((y - static_cast<float>(j) - 0.8f) / 0.4f + 0.5f, 0.0f, 1.0f);
        for (int a = 0; a < around; ++a) {
            const float th = 2 * static_cast<float>(kPi) * static_cast<float>(a) / around;
            p.skin.positions.push_back({0.18f * std::cos(th), y, 0.18f * std::sin(th)});
            p.skin.normals.push_back({std::cos(th), 0, std::sin(th)});
            const float w1 = y >= 2.0f ? 1.0f : f;
            p.skin.joints[0].push_back({static_cast<std::uint16_t>(y >= 2.0f ? 2 : j),
                                        static_cast<std::uint16_t>(y >= 2.0f ? 2 : j + 1), 0, 0});
            p.skin.weights[0].push_back({1 - w1, w1, 0, 0});
        }
    }
    for (int r = 0; r + 1 < rings; ++r)
        for (int a = 0; a < around; ++a) {
            const auto i0 = static_cast<std::uint32_t>(r * around + a),
                       i1 = static_cast<std::uint32_t>(r * around + (a + 1) % around);
            const auto i2 = i0 + around, i3 = i1 + around;
            p.indices.insert(p.indices.end(), {i0, i2, i1, i1, i2, i3});
        }
    runtime::GltfMaterial skin_material;
    skin_material.base_color = {0.85f, 0.62f, 0.50f, 1.0f};
    skin_material.double_sided = true;  // an open tube
    m->materials.push_back(skin_material);
    p.material = 0;
    runtime::GltfMesh mesh;
    mesh.name = "arm";
    mesh.primitives.push_back(std::move(p));
    m->meshes.push_back(std::move(mesh));
    // Rotations about z, keys every 0.5 s: the elbow 0..100 degrees, the shoulder -20..30.
    runtime::GltfAnimation anim;
    anim.name = "bend";
    for (int joint : {0, 1}) {
        runtime::GltfSampler s;
        for (int k = 0; k <= 8; ++k) {
            const double t = 0.5 * k;
            const double deg =
                joint == 1 ? 50 - 50 * std::cos(2 * kPi * t / 4) : 5 - 25 * std::cos(2 * kPi * t / 4 + 1);
            const glm::dquat q = glm::angleAxis(glm::radians(deg), glm::dvec3(0, 0, 1));
            s.times.push_back(static_cast<float>(t));
            s.values.push_back(glm::vec4(q.x, q.y, q.z, q.w));
        }
        anim.samplers.push_back(std::move(s));
        anim.channels.push_back({joint, runtime::GltfChannel::Path::rotation, joint});
    }
    anim.duration_s = 4.0;
    m->animations.push_back(std::move(anim));
    return m;
}

// Puts the viewer so that a model of this box spans about 0.22 m of the screen, its
// centre on the screen plane.
void frame_model(DemoScene& demo, const runtime::Aabb& box) {
    const glm::dvec3 size = box.size();
    const double extent = std::max({size.x, size.y, size.z, 1e-6});
    demo.platform.origin = box.centre();
    demo.platform.world_units_per_metre = extent / 0.22;
}

}  // namespace

DemoScene build_morph() {
    auto scene = std::make_unique<runtime::Scene>();
    light(*scene, {0.12f, 0.12f, 0.16f});
    auto [sphere, cube] = sphere_and_cube();
    auto morph = runtime::Morph::create({std::make_shared<const runtime::Mesh>(std::move(sphere)),
                                         std::make_shared<const runtime::Mesh>(std::move(cube))});
    auto owned = std::make_shared<runtime::Morph>(std::move(*morph));  // both meshes have the same triangles
    runtime::Material m = shiny(glm::vec3(1.0f));
    m.vertex_color = true;
    add_shape(scene->root(), "morph", owned->mesh(), m);
    // Sphere to cube in 2 s, a pause, back in 2 s, a pause: for ever.
    runtime::Alpha::Params a;
    a.mode = runtime::Alpha::kIncreasing | runtime::Alpha::kDecreasing;
    a.increasing = a.decreasing = 2 * kNanosPerSecond;
    a.increasing_ramp = a.decreasing_ramp = 500 * kNanosPerMilli;
    a.at_one = a.at_zero = 500 * kNanosPerMilli;
    // The behaviour keeps the morph alive.
    struct Owning final : runtime::Behavior {
        std::shared_ptr<runtime::Morph> morph;
        runtime::MorphInterpolator interp;
        Owning(std::shared_ptr<runtime::Morph> m, const runtime::Alpha& al)
            : morph(std::move(m)), interp(al, morph.get()) {}
        void update(Time t) override { interp.update(t); }
    };
    scene->add_behavior(std::make_unique<Owning>(owned, runtime::Alpha(a)));
    DemoScene demo;
    demo.scene = std::move(scene);
    runtime::Aabb box;
    box.add(glm::dvec3(-1.0));
    box.add(glm::dvec3(1.0));
    frame_model(demo, box);
    return demo;
}

DemoScene build_skinned() {
    auto scene = std::make_unique<runtime::Scene>();
    light(*scene, {0.15f, 0.17f, 0.20f});
    runtime::GltfSceneOptions o;
    o.clip = 0;
    runtime::GltfAnimator::add(*scene, scene->root(), arm_model(), o);
    DemoScene demo;
    demo.scene = std::move(scene);
    runtime::Aabb box;
    box.add({-1.6, -0.2, -0.5});
    box.add({1.6, 2.6, 0.5});
    frame_model(demo, box);
    return demo;
}

Result<DemoScene> build_gltf(const std::string& path, const std::string& clip, bool dqs) {
    auto loaded = runtime::load_model_and_clip(path, clip);
    if (!loaded) return loaded.error();
    for (const std::string& w : loaded->model.warnings) std::fprintf(stderr, "vergence: warning: %s\n", w.c_str());
    const int index = loaded->clip;
    auto scene = std::make_unique<runtime::Scene>();
    light(*scene, {0.30f, 0.33f, 0.38f});
    runtime::GltfSceneOptions o;
    o.clip = index;
    o.method = dqs ? runtime::SkinningMethod::dqs : runtime::SkinningMethod::lbs;
    auto shared = std::make_shared<const runtime::GltfModel>(std::move(loaded->model));
    auto* animator = runtime::GltfAnimator::add(*scene, scene->root(), shared, o);
    if (animator->bounds().empty()) return Error{path + ": the model has nothing to draw"};
    DemoScene demo;
    demo.scene = std::move(scene);
    frame_model(demo, animator->bounds());
    return demo;
}

}  // namespace vergence::sims
