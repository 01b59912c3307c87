// The interaction scenes. `collision`: the textbook's collision example, two objects moving
// toward each other and apart, each turning red while it touches something and back on exit
// (Java 3D's WakeupOnCollisionEntry and Exit). `pick`: objects on a table to pick up and move
// (Java 3D's PickRotate, PickTranslate and PickZoom behaviours, and a grab), colliding the
// same way. Both print each collision event.
#include <cstdio>
#include <functional>
#include <map>

#include "interaction/collision_world.h"
#include "runtime/scene/shapes.h"
#include "sims/scenes/demo_scenes.h"
#include "sims/scenes/scene_building.h"

namespace vergence::sims {
namespace {

// Runs the collision world each fixed update, after the interpolators (and the pick
// behaviours) have moved the objects; a shape is red while it touches anything, each entry
// and exit is printed, and each entry calls on_entry (the demo's haptic pulse).
class CollisionColours final : public runtime::Behavior {
public:
    struct Armed {
        runtime::Shape* shape;
        interaction::CollisionPrecision precision;
    };
    CollisionColours(runtime::Scene& scene, std::vector<Armed> armed) : scene_(scene) {
        for (const Armed& a : armed) {
            world_.arm(a.shape, a.precision);
            shapes_[a.shape->name()] = {a.shape, a.shape->material(), 0};
        }
    }
    std::function<void()> on_entry;
    void update(Time t) override {
        for (const auto& e : world_.step(scene_, step_++)) {
            if (e.kind == interaction::CollisionEvent::Kind::movement) continue;
            const bool entry = e.kind == interaction::CollisionEvent::Kind::entry;
            if (entry && on_entry) on_entry();
            for (const std::string* name : {&e.a, &e.b}) {
                auto it = shapes_.find(*name);
                if (it == shapes_.end()) continue;
                Colour& c = it->second;
                c.contacts += entry ? 1 : -1;
                c.shape->set_material(c.contacts > 0 ? matte({0.9f, 0.1f, 0.1f}) : c.own);
            }
            std::printf("collision %s: %s and %s at step %lld (t = %.4f s)\n",
                        std::string(interaction::collision_kind_name(e.kind)).c_str(), e.a.c_str(), e.b.c_str(),
                        static_cast<long long>(e.step), to_seconds(t));
        }
    }

private:
    struct Colour {
        runtime::Shape* shape;
        runtime::Material own;
        int contacts;
    };
    runtime::Scene& scene_;
    std::map<std::string, Colour> shapes_;
    interaction::CollisionWorld world_;
    std::int64_t step_ = 1;  // numbered as the frame loop numbers fixed steps: step 0 is the run's start
};

std::unique_ptr<runtime::Scene> lit_scene() {
    auto scene = std::make_unique<runtime::Scene>();
    scene->background = {0.12f, 0.13f, 0.16f};
    scene->ambient_light = glm::vec3(0.25f);
    scene->directional_lights = {{{-0.4f, -0.8f, -0.5f}, {1.0f, 0.97f, 0.9f}}};
    return scene;
}

}  // namespace

DemoScene build_collision() {
    auto scene = lit_scene();
    auto& root = scene->root();
    // A sphere and a box on the x axis, each swinging 1.5 units toward the other and back
    // every 4 s: they meet in the middle for a while each cycle.
    runtime::Transform* left = place(root, "left", glm::dmat4(1.0));
    runtime::Transform* right = place(root, "right", glm::dmat4(1.0));
    runtime::Shape* sphere =
        add_shape(*left, "sphere", std::make_shared<const runtime::Mesh>(runtime::make_sphere(0.5, 32, 16)),
                  shiny({0.2f, 0.5f, 0.95f}));
    runtime::Shape* box =
        add_shape(*right, "box", std::make_shared<const runtime::Mesh>(runtime::make_box(0.4, 0.4, 0.4)),
                  shiny({0.95f, 0.75f, 0.2f}));
    runtime::Alpha::Params a;
    a.mode = runtime::Alpha::kIncreasing | runtime::Alpha::kDecreasing;
    a.increasing = a.decreasing = 2 * kNanosPerSecond;
    a.increasing_ramp = a.decreasing_ramp = 600 * kNanosPerMilli;
    scene->add_behavior(std::make_unique<runtime::PositionInterpolator>(runtime::Alpha(a), left, -2.0, -0.35));
    scene->add_behavior(std::make_unique<runtime::PositionInterpolator>(runtime::Alpha(a), right, 2.0, 0.35));
    using P = interaction::CollisionPrecision;
    auto colours = std::make_unique<CollisionColours>(
        *scene, std::vector<CollisionColours::Armed>{{sphere, P::geometry}, {box, P::box}});
    DemoScene demo;
    demo.on_collision_entry = &colours->on_entry;
    scene->add_behavior(std::move(colours));
    demo.scene = std::move(scene);
    demo.platform.world_units_per_metre = 5.0 / 0.3;
    return demo;
}

DemoScene build_pick() {
    auto scene = lit_scene();
    auto& root = scene->root();
    // Ten world units per metre: the 0.6 m screen spans x from -3 to 3 at z = 0. A table top
    // (its top face at y = -1.2) and, 0.05 above it, a cube 0.8 wide at x = -1.5 and a
    // sphere of radius 0.5 at x = 1.5; a cone stands at the back. The three are on writable
    // transforms ("cube place", "sphere place", "cone place"); the table is not.
    runtime::Transform* table = place(root, "table place", translation(0, -1.3, -0.4));
    runtime::Shape* top =
        add_shape(*table, "table", std::make_shared<const runtime::Mesh>(runtime::make_box(3.0, 0.1, 0.9)),
                  matte({0.45f, 0.32f, 0.22f}));
    struct Item {
        const char* place;
        const char* name;
        runtime::Mesh mesh;
        glm::dvec3 at;
        glm::vec3 colour;
    };
    Item items[] = {{"cube place", "cube", runtime::make_box(0.4, 0.4, 0.4), {-1.5, -0.75, 0}, {0.95f, 0.75f, 0.2f}},
                    {"sphere place", "sphere", runtime::make_sphere(0.5, 32, 16), {1.5, -0.65, 0}, {0.2f, 0.5f, 0.95f}},
                    {"cone place", "cone", runtime::make_cone(0.4, 1.0, 32), {0, -0.65, -0.9}, {0.3f, 0.8f, 0.35f}}};
    std::vector<runtime::Shape*> shapes;
    for (Item& it : items) {
        runtime::Transform* t = place(root, it.place, translation(it.at.x, it.at.y, it.at.z));
        t->set_writable(true);
        shapes.push_back(
            add_shape(*t, it.name, std::make_shared<const runtime::Mesh>(std::move(it.mesh)), shiny(it.colour)));
    }
    using P = interaction::CollisionPrecision;
    auto colours = std::make_unique<CollisionColours>(
        *scene, std::vector<CollisionColours::Armed>{
                    {top, P::box}, {shapes[0], P::box}, {shapes[1], P::sphere}, {shapes[2], P::geometry}});
    DemoScene demo;
    demo.on_collision_entry = &colours->on_entry;
    scene->add_behavior(std::move(colours));
    demo.scene = std::move(scene);
    demo.platform.world_units_per_metre = 10.0;
    return demo;
}

}  // namespace vergence::sims
