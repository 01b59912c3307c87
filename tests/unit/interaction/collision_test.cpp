// Collision events on scripted motions whose contact steps are worked out by hand: entry and
// exit on exactly the right fixed step, by bounds and by geometry, and a teleport.
#include <gtest/gtest.h>

#include <glm/gtc/matrix_transform.hpp>

#include "interaction/collision_world.h"
#include "runtime/scene/shapes.h"

using namespace vergence;
using namespace vergence::interaction;
using namespace vergence::runtime;

namespace {

constexpr double kStepHz = 120.0;

struct Mover {
    Scene scene;
    Transform* t = nullptr;
    Shape* shape = nullptr;
    Shape* wall = nullptr;
    explicit Mover(const Mesh& moving, glm::dvec3 wall_half = {0.5, 2, 2}) {
        t = scene.root().add(std::make_unique<Transform>("mover"));
        shape = t->add(std::make_unique<Shape>("ball", std::make_shared<const Mesh>(moving), Material{}));
        // A wall: a box 1 wide in x (from 0 to 1), by default 4 high and deep.
        Transform* w = scene.root().add(
            std::make_unique<Transform>("wall place", glm::translate(glm::dmat4(1.0), glm::dvec3(0.5, 0, 0))));
        wall = w->add(std::make_unique<Shape>(
            "wall", std::make_shared<const Mesh>(make_box(wall_half.x, wall_half.y, wall_half.z)), Material{}));
    }
    // Runs steps 0..n-1 with the mover at x(t); returns the events.
    template <class F>
    std::vector<CollisionEvent> run(CollisionWorld& w, int n, F x) {
        std::vector<CollisionEvent> all;
        for (int k = 0; k < n; ++k) {
            t->set_matrix(glm::translate(glm::dmat4(1.0), glm::dvec3(x(k / kStepHz), 0, 0)));
            for (auto& e : w.step(scene, k)) all.push_back(e);
        }
        return all;
    }
};

std::vector<CollisionEvent> only(const std::vector<CollisionEvent>& e, CollisionEvent::Kind k) {
    std::vector<CollisionEvent> out;
    for (const auto& x : e)
        if (x.kind == k) out.push_back(x);
    return out;
}

}  // namespace

// A ball of radius 0.5 (its bounding sphere) from x = -3 at 0.7 units/s through the wall
// (x from 0 to 1): touching from centre x = -0.5, at t = 2.5 / 0.7 = 3.5714 s, so the first
// step in contact is ceil(3.5714 * 120) = 429; out again after centre x = 1.5, at
// t = 4.5 / 0.7 = 6.4286 s, so the first step without contact is ceil(771.43) = 772.
TEST(Collision, SphereBoundsEnterAndLeaveOnTheRightSteps) {
    Mover m(
        make_box(0.5 / std::sqrt(3.0), 0.5 / std::sqrt(3.0), 0.5 / std::sqrt(3.0)));  // its bounding sphere: radius 0.5
    CollisionWorld w;
    w.arm(m.shape, CollisionPrecision::sphere);
    w.arm(m.wall, CollisionPrecision::box);
    const auto e = m.run(w, 900, [](double t) { return -3 + 0.7 * t; });
    const auto entry = only(e, CollisionEvent::Kind::entry), exit = only(e, CollisionEvent::Kind::exit);
    ASSERT_EQ(entry.size(), 1u);
    EXPECT_EQ(entry[0].step, 429);
    EXPECT_EQ(entry[0].a, "ball");
    EXPECT_EQ(entry[0].b, "wall");
    ASSERT_EQ(exit.size(), 1u);
    EXPECT_EQ(exit[0].step, 772);
    // Movement on every step in between (the ball moves every step).
    EXPECT_EQ(only(e, CollisionEvent::Kind::movement).size(), static_cast<std::size_t>(771 - 429));
}

// By geometry (the triangles themselves): a cube of half-extent 0.25 from x = -2 at
// 0.6 units/s through a bar 1 long in x and 0.4 by 0.4 across, thinner than the cube, so
// their surfaces cross all the while they overlap. Faces meet when the cube's centre is at
// x = -0.25: t = 1.75 / 0.6 s, step 1.75 / 0.6 * 120 = 350 (exactly touching there, which
// may count either way); it leaves after x = 1.25: step 3.25 / 0.6 * 120 = 650, so the first
// step without contact is 651 (or 650).
TEST(Collision, GeometryPrecisionWithTouchingFaces) {
    Mover m(make_box(0.25, 0.25, 0.25), {0.5, 0.2, 0.2});
    CollisionWorld w;
    w.arm(m.shape, CollisionPrecision::geometry);
    w.arm(m.wall, CollisionPrecision::geometry);
    const auto e = m.run(w, 800, [](double t) { return -2 + 0.6 * t; });
    const auto entry = only(e, CollisionEvent::Kind::entry), exit = only(e, CollisionEvent::Kind::exit);
    ASSERT_EQ(entry.size(), 1u);
    EXPECT_NEAR(static_cast<double>(entry[0].step), 350, 1);  // the touching step itself may go either way
    ASSERT_EQ(exit.size(), 1u);
    EXPECT_NEAR(static_cast<double>(exit[0].step), 651, 1);
}

// Teleports: straight through the wall in one step (never in contact at a step: no event),
// into it (entry on that step), out (exit on the very next step, whatever Bullet's cached
// contacts say).
TEST(Collision, TeleportsThroughAndIntoAVolume) {
    Mover m(make_box(0.1, 0.1, 0.1));
    CollisionWorld w;
    w.arm(m.shape, CollisionPrecision::box);
    w.add_volume("zone", {0.5, 0, 0}, {0.5, 2, 2});
    const double xs[] = {-5, 5, -5, 0.5, 0.5, 5, -5};
    std::vector<CollisionEvent> all;
    for (int k = 0; k < 7; ++k) {
        m.t->set_matrix(glm::translate(glm::dmat4(1.0), glm::dvec3(xs[k], 0, 0)));
        for (auto& e : w.step(m.scene, k))
            if (e.b == "zone" || e.a == "zone") all.push_back(e);
    }
    ASSERT_EQ(all.size(), 2u);  // entry at 3; no movement at 4 (it did not move); exit at 5
    EXPECT_EQ(all[0].kind, CollisionEvent::Kind::entry);
    EXPECT_EQ(all[0].step, 3);
    EXPECT_EQ(all[1].kind, CollisionEvent::Kind::exit);
    EXPECT_EQ(all[1].step, 5);
}

TEST(Collision, ASwitchedOffShapeLeaves) {
    Scene scene;
    auto* sw = scene.root().add(std::make_unique<Switch>("s"));
    Shape* a = sw->add(std::make_unique<Shape>("a", std::make_shared<const Mesh>(make_box(1, 1, 1)), Material{}));
    Shape* b =
        scene.root().add(std::make_unique<Shape>("b", std::make_shared<const Mesh>(make_box(1, 1, 1)), Material{}));
    CollisionWorld w;
    w.arm(a, CollisionPrecision::box);
    w.arm(b, CollisionPrecision::capsule);
    auto e = w.step(scene, 0);
    ASSERT_EQ(e.size(), 1u);
    EXPECT_EQ(e[0].kind, CollisionEvent::Kind::entry);
    EXPECT_TRUE(w.in_contact("a", "b"));
    sw->set_which(Switch::kNone);
    e = w.step(scene, 1);
    ASSERT_EQ(e.size(), 1u);
    EXPECT_EQ(e[0].kind, CollisionEvent::Kind::exit);
    EXPECT_FALSE(w.in_contact("a", "b"));
}
