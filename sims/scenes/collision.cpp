// The textbook's collision example: two objects moving toward each other and apart, each
// turning red while they touch and back on exit (Java 3D's WakeupOnCollisionEntry and
// Exit). Headless runs print each event.
#include <cstdio>

#include "interaction/collision_world.h"
#include "runtime/scene/shapes.h"
#include "sims/scenes/demo_scenes.h"
#include "sims/scenes/scene_building.h"

namespace vergence::sims {
namespace {

// Runs the collision world each fixed update, after the interpolators have moved the
// objects; recolours on entry and exit and prints the events.
class CollisionColours final : public runtime::Behavior {
public:
    CollisionColours(runtime::Scene& scene, runtime::Shape* a, runtime::Shape* b) : scene_(scene), a_(a), b_(b) {
        world_.arm(a, interaction::CollisionPrecision::geometry);
        world_.arm(b, interaction::CollisionPrecision::box);
        colour_a_ = a->material();
        colour_b_ = b->material();
    }
    void update(Time t) override {
        for (const auto& e : world_.step(scene_, step_++)) {
            if (e.kind == interaction::CollisionEvent::Kind::movement) continue;
            const bool entry = e.kind == interaction::CollisionEvent::Kind::entry;
            a_->set_material(entry ? matte({0.9f, 0.1f, 0.1f}) : colour_a_);
            b_->set_material(entry ? matte({0.9f, 0.1f, 0.1f}) : colour_b_);
            std::printf("collision %s: %s and %s at step %lld (t = %.4f s)\n", std::string(interaction::collision_kind_name(e.kind)).c_str(),
                        e.a.c_str(), e.b.c_str(), static_cast<long long>(e.step), to_seconds(t));
        }
    }

private:
    runtime::Scene& scene_;
    runtime::Shape *a_, *b_;
    runtime::Material colour_a_, colour_b_;
    interaction::CollisionWorld world_;
    std::int64_t step_ = 0;
};

}  // namespace

DemoScene build_collision() {
    auto scene = std::make_unique<runtime::Scene>();
    scene->background = {0.12f, 0.13f, 0.16f};
    scene->ambient_light = glm::vec3(0.25f);
    scene->directional_lights = {{{-0.4f, -0.8f, -0.5f}, {1.0f, 0.97f, 0.9f}}};
    auto& root = scene->root();
    // A sphere and a box on the x axis, each swinging 1.5 units toward the other and back
    // every 4 s: they meet in the middle for a while each cycle.
    runtime::Transform* left = place(root, "left", glm::dmat4(1.0));
    runtime::Transform* right = place(root, "right", glm::dmat4(1.0));
    runtime::Shape* sphere = add_shape(*left, "sphere", std::make_shared<const runtime::Mesh>(runtime::make_sphere(0.5, 32, 16)),
                                       shiny({0.2f, 0.5f, 0.95f}));
    runtime::Shape* box = add_shape(*right, "box", std::make_shared<const runtime::Mesh>(runtime::make_box(0.4, 0.4, 0.4)),
                                    shiny({0.95f, 0.75f, 0.2f}));
    runtime::Alpha::Params a;
    a.mode = runtime::Alpha::kIncreasing | runtime::Alpha::kDecreasing;
    a.increasing = a.decreasing = 2 * kNanosPerSecond;
    a.increasing_ramp = a.decreasing_ramp = 600 * kNanosPerMilli;
    scene->add_behavior(std::make_unique<runtime::PositionInterpolator>(runtime::Alpha(a), left, -2.0, -0.35));
    scene->add_behavior(std::make_unique<runtime::PositionInterpolator>(runtime::Alpha(a), right, 2.0, 0.35));
    scene->add_behavior(std::make_unique<CollisionColours>(*scene, sphere, box));
    DemoScene demo;
    demo.scene = std::move(scene);
    demo.platform.world_units_per_metre = 5.0 / 0.3;
    return demo;
}

}  // namespace vergence::sims
