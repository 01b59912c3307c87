// Pick-rotate, pick-translate, pick-zoom and grab, from a mouse and from a controller, on a
// cube whose motion under each drag is worked out by hand (Java 3D's factors for the mouse).
#include <gtest/gtest.h>

#include <glm/gtc/matrix_transform.hpp>

#include "interaction/collision_world.h"
#include "interaction/pick_behaviors.h"
#include "runtime/scene/shapes.h"

using namespace vergence;
using namespace vergence::interaction;
using namespace vergence::runtime;

namespace {

// A unit cube (half size 0.5) 5 in front of the eye at the origin, its transform writable.
struct Table {
    Scene scene;
    Transform* place = nullptr;
    Shape* cube = nullptr;
    PickWorld world;
    explicit Table(const glm::dmat4& parent = glm::dmat4(1.0)) {
        Transform* p = scene.root().add(std::make_unique<Transform>("parent", parent));
        place =
            p->add(std::make_unique<Transform>("cube place", glm::translate(glm::dmat4(1.0), glm::dvec3(0, 0, -5))));
        place->set_writable(true);
        cube = place->add(
            std::make_unique<Shape>("cube", std::make_shared<const Mesh>(make_box(0.5, 0.5, 0.5)), Material{}));
    }
    glm::dvec3 origin() const { return glm::dvec3(world_matrix(*place)[3]); }
};

// The mouse at `pixel` (y down), the eye at the origin looking down -z through a screen 1
// away whose pixels are 1/100 wide, centred on pixel (0, 0).
Pointer mouse(glm::dvec2 pixel, Manipulation held) {
    Pointer p;
    p.ray = {{0, 0, 0}, glm::dvec3(pixel.x / 100, -pixel.y / 100, -1)};
    p.cursor = pixel;
    p.held = held;
    return p;
}

Pointer controller(const glm::dvec3& at, const glm::dquat& q, Manipulation held) {
    Pointer p;
    p.position = at;
    p.orientation = q;
    p.ray = ray_from_pose(at, q);
    p.held = held;
    return p;
}

void expect_near(const glm::dvec3& a, const glm::dvec3& b, double tol = 1e-9) {
    EXPECT_NEAR(a.x, b.x, tol);
    EXPECT_NEAR(a.y, b.y, tol);
    EXPECT_NEAR(a.z, b.z, tol);
}

// The rotation part of a world matrix applied to a direction.
glm::dvec3 turn(const Transform& t, const glm::dvec3& v) { return glm::dvec3(world_matrix(t) * glm::dvec4(v, 0.0)); }

const glm::dquat kIdentity(1, 0, 0, 0);

}  // namespace

// Right drag: the cube's front face (z = -4.5) is picked at the centre; the cursor moves to
// pixel (22.2..., 0), a ray through x = 1 at z = -4.5 (1/4.5 per unit of depth): the picked
// point follows it on the plane z = -4.5, so the cube's centre goes to (1, 0, -5).
TEST(PickBehaviors, MouseTranslateKeepsThePickedPointUnderTheCursor) {
    Table t;
    PickBehaviors b(t.world);
    auto e = b.update(t.scene, mouse({0, 0}, Manipulation::translate), 0);
    ASSERT_EQ(e.size(), 1u);
    EXPECT_EQ(e[0].kind, ManipulationEvent::Kind::pick);
    EXPECT_EQ(e[0].node, "cube place");
    EXPECT_EQ(e[0].shape, "cube");
    expect_near(e[0].point, {0, 0, -4.5});
    b.update(t.scene, mouse({100.0 / 4.5, 0}, Manipulation::translate), 1);
    expect_near(t.origin(), {1, 0, -5});
    // Down 50 pixels: the ray's y at z = -4.5 is -0.5 * 4.5 = -2.25 (screen y is down).
    b.update(t.scene, mouse({100.0 / 4.5, 50}, Manipulation::translate), 2);
    expect_near(t.origin(), {1, -2.25, -5});
    e = b.update(t.scene, mouse({100.0 / 4.5, 50}, Manipulation::none), 3);
    ASSERT_EQ(e.size(), 1u);
    EXPECT_EQ(e[0].kind, ManipulationEvent::Kind::drop);
    EXPECT_EQ(e[0].step, 3);
    expect_near(e[0].point, {1, -2.25, -5});
    // Released, the cursor moves the cube no more.
    b.update(t.scene, mouse({0, 0}, Manipulation::none), 4);
    expect_near(t.origin(), {1, -2.25, -5});
}

// Left drag 10 pixels right, then 5 down: 0.3 rad about the screen's up axis, then 0.15 rad
// about its right axis, about the cube's own centre, which stays where it is.
TEST(PickBehaviors, MouseRotateTurnsThirtyMilliradiansPerPixel) {
    Table t;
    PickBehaviors b(t.world);
    b.update(t.scene, mouse({0, 0}, Manipulation::rotate), 0);
    b.update(t.scene, mouse({10, 0}, Manipulation::rotate), 1);
    expect_near(turn(*t.place, {1, 0, 0}), {std::cos(0.3), 0, -std::sin(0.3)});
    expect_near(t.origin(), {0, 0, -5});
    b.update(t.scene, mouse({10, 5}, Manipulation::rotate), 2);
    // Rx(0.15) * Ry(0.3) applied to +z: Ry gives (sin 0.3, 0, cos 0.3); Rx turns y toward z:
    // (x, y cos - z sin, y sin + z cos) = (sin 0.3, -cos 0.3 sin 0.15, cos 0.3 cos 0.15).
    expect_near(turn(*t.place, {0, 0, 1}),
                {std::sin(0.3), -std::cos(0.3) * std::sin(0.15), std::cos(0.3) * std::cos(0.15)});
    expect_near(t.origin(), {0, 0, -5});
}

// Middle drag 25 pixels down: 25 * 0.04 = 1 unit toward the eye; up again moves it away.
TEST(PickBehaviors, MouseZoomMovesAlongThePressRay) {
    Table t;
    PickBehaviors b(t.world);
    b.update(t.scene, mouse({0, 0}, Manipulation::zoom), 0);
    b.update(t.scene, mouse({3, 25}, Manipulation::zoom), 1);
    expect_near(t.origin(), {0, 0, -4});
    b.update(t.scene, mouse({3, -25}, Manipulation::zoom), 2);
    expect_near(t.origin(), {0, 0, -6});
}

// The controller at the origin points at the cube (hit 4.5 away) and turns 90 degrees left:
// the picked point swings to (-4.5, 0, 0), and the cube's centre, 0.5 behind it along -z, to
// (-4.5, 0, -0.5) (translation only: the cube does not turn).
TEST(PickBehaviors, ControllerTranslateIsALaserPointer) {
    Table t;
    PickBehaviors b(t.world);
    b.update(t.scene, controller({0, 0, 0}, kIdentity, Manipulation::translate), 0);
    b.update(t.scene, controller({0, 0, 0}, glm::angleAxis(M_PI / 2, glm::dvec3(0, 1, 0)), Manipulation::translate), 1);
    expect_near(t.origin(), {-4.5, 0, -0.5});
    expect_near(turn(*t.place, {1, 0, 0}), {1, 0, 0});
}

// The controller rolls 30 degrees about its pointing axis: the cube rolls the same about its
// own centre. Then it pushes 0.25 forward: with the gain of 4 the cube goes 1 further away.
TEST(PickBehaviors, ControllerRotateFollowsItsTurnAndZoomItsPush) {
    Table t;
    PickBehaviors b(t.world);
    const glm::dquat roll = glm::angleAxis(M_PI / 6, glm::dvec3(0, 0, 1));
    b.update(t.scene, controller({0, 0, 0}, kIdentity, Manipulation::rotate), 0);
    b.update(t.scene, controller({0, 0, 0}, roll, Manipulation::rotate), 1);
    expect_near(turn(*t.place, {1, 0, 0}), {std::cos(M_PI / 6), std::sin(M_PI / 6), 0});
    expect_near(t.origin(), {0, 0, -5});
    b.update(t.scene, controller({0, 0, 0}, kIdentity, Manipulation::none), 2);
    b.update(t.scene, controller({0, 0, 0}, kIdentity, Manipulation::zoom), 3);
    b.update(t.scene, controller({0, 0, -0.25}, kIdentity, Manipulation::zoom), 4);
    expect_near(t.origin(), {0, 0, -6});
}

// Grab at the origin, then carry: the controller goes to (1, 2, 3) turned 90 degrees about
// y, which takes the cube's offset (0, 0, -5) to (-5, 0, 0): the cube ends at (-4, 2, 3),
// turned the same. The transform sits under a parent that moves and turns it, so the local
// matrix must undo the parent's.
TEST(PickBehaviors, GrabCarriesTheObjectRigidlyUnderAnyParent) {
    const glm::dmat4 parent =
        glm::rotate(glm::translate(glm::dmat4(1.0), glm::dvec3(10, 0, 0)), 0.7, glm::dvec3(0, 1, 0));
    Table t(parent);
    // Put the cube back at (0, 0, -5) in the world under that parent.
    t.place->set_matrix(glm::inverse(parent) * glm::translate(glm::dmat4(1.0), glm::dvec3(0, 0, -5)));
    PickBehaviors b(t.world);
    auto e = b.update(t.scene, controller({0, 0, 0}, kIdentity, Manipulation::grab), 0);
    ASSERT_EQ(e.size(), 1u);
    EXPECT_EQ(e[0].manipulation, Manipulation::grab);
    const glm::dquat q = glm::angleAxis(M_PI / 2, glm::dvec3(0, 1, 0));
    b.update(t.scene, controller({1, 2, 3}, q, Manipulation::grab), 1);
    expect_near(t.origin(), {-4, 2, 3});
    expect_near(turn(*t.place, {0, 0, 1}), {1, 0, 0});
}

// Only writable transforms move, and the nearest hit decides: a wall in front of the cube
// (under a transform that is not writable) takes the press, and nothing is picked.
TEST(PickBehaviors, NothingWritableUnderTheRayPicksNothing) {
    Table t;
    Transform* w = t.scene.root().add(
        std::make_unique<Transform>("wall place", glm::translate(glm::dmat4(1.0), glm::dvec3(0, 0, -2))));
    w->add(std::make_unique<Shape>("wall", std::make_shared<const Mesh>(make_box(1, 1, 0.1)), Material{}));
    PickBehaviors b(t.world);
    EXPECT_TRUE(b.update(t.scene, controller({0, 0, 0}, kIdentity, Manipulation::grab), 0).empty());
    b.update(t.scene, controller({3, 0, 0}, kIdentity, Manipulation::grab), 1);
    EXPECT_EQ(b.target(), nullptr);  // holding the button does not pick again
    expect_near(t.origin(), {0, 0, -5});
    // From (3, 0, 0) aimed at the cube's centre, direction (-3, 0, -5): past the wall's edge
    // (x = 1.8 at z = -2), into the cube's front face at x = 0.3: picked.
    b.update(t.scene, controller({3, 0, 0}, kIdentity, Manipulation::none), 2);
    const auto e = b.update(
        t.scene, controller({3, 0, 0}, glm::angleAxis(std::atan2(3.0, 5.0), glm::dvec3(0, 1, 0)), Manipulation::grab),
        3);
    ASSERT_EQ(e.size(), 1u);
    EXPECT_EQ(e[0].shape, "cube");
    expect_near(e[0].point, {0.3, 0, -4.5}, 1e-6);
}

// Switching buttons mid-drag drops and picks again: two events on the same step.
TEST(PickBehaviors, ChangingTheButtonDropsThenPicks) {
    Table t;
    PickBehaviors b(t.world);
    b.update(t.scene, controller({0, 0, 0}, kIdentity, Manipulation::translate), 0);
    const auto e = b.update(t.scene, controller({0, 0, 0}, kIdentity, Manipulation::rotate), 5);
    ASSERT_EQ(e.size(), 2u);
    EXPECT_EQ(e[0].kind, ManipulationEvent::Kind::drop);
    EXPECT_EQ(e[0].manipulation, Manipulation::translate);
    EXPECT_EQ(e[1].kind, ManipulationEvent::Kind::pick);
    EXPECT_EQ(e[1].manipulation, Manipulation::rotate);
    EXPECT_EQ(e[1].step, 5);
}

// A grabbed cube still collides: carried at 0.1 per step toward a volume whose near face
// is at x = 2.05, its face (x + 0.5) passes 2.05 when the controller is at x = 1.6, step 16.
TEST(PickBehaviors, AGrabbedObjectStillCollides) {
    Table t;
    CollisionWorld c;
    c.arm(t.cube, CollisionPrecision::box);
    c.add_volume("shelf", {3.05, 0, -5}, {1, 1, 1});
    PickBehaviors b(t.world);
    std::vector<CollisionEvent> events;
    for (int k = 0; k <= 20; ++k) {
        b.update(t.scene, controller({0.1 * k, 0, 0}, kIdentity, Manipulation::grab), k);
        for (auto& ev : c.step(t.scene, k)) events.push_back(ev);
    }
    ASSERT_FALSE(events.empty());
    EXPECT_EQ(events[0].kind, CollisionEvent::Kind::entry);
    EXPECT_EQ(events[0].step, 16);
    EXPECT_TRUE(c.in_contact("cube", "shelf"));
}

// With a tolerance (Java 3D's PickCanvas), a press just beside the cube still picks it: the
// cube's edge is at x = 0.5 on the face 4.5 away, 0.111 rad; a ray at 0.12 rad misses, and
// a cone of 0.02 rad around it reaches the edge.
TEST(PickBehaviors, AToleranceConePicksJustBeside) {
    Table t;
    PickBehaviorOptions o;
    PickBehaviors strict(t.world);
    const glm::dquat beside = glm::angleAxis(-0.12, glm::dvec3(0, 1, 0));  // turned right
    EXPECT_TRUE(strict.update(t.scene, controller({0, 0, 0}, beside, Manipulation::grab), 0).empty());
    o.tolerance_rad = 0.02;
    PickBehaviors tolerant(t.world, o);
    const auto e = tolerant.update(t.scene, controller({0, 0, 0}, beside, Manipulation::grab), 0);
    ASSERT_EQ(e.size(), 1u);
    EXPECT_EQ(e[0].shape, "cube");
}
