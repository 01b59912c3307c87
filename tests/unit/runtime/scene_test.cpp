#include <gtest/gtest.h>

#include <memory>

#include <glm/gtc/matrix_transform.hpp>

#include "runtime/animation/interpolators.h"
#include "runtime/scene/depth_range.h"
#include "runtime/scene/scene.h"
#include "runtime/scene/shapes.h"

namespace vergence::runtime {
namespace {

std::shared_ptr<const Mesh> unit_sphere() { return std::make_shared<const Mesh>(make_sphere(1.0, 16, 8)); }
std::shared_ptr<const Mesh> box(double hx, double hy, double hz) {
    return std::make_shared<const Mesh>(make_box(hx, hy, hz));
}
glm::dmat4 at(double x, double y, double z) { return glm::translate(glm::dmat4(1), glm::dvec3(x, y, z)); }

TEST(Scene, BoundsPropagateUpwardThroughTransforms) {
    Scene s;
    auto* g = s.root().add(std::make_unique<Transform>("g", at(10, 0, 0)));
    auto* a = g->add(std::make_unique<Transform>("a", at(0, 2, 0)));
    a->add(std::make_unique<Shape>("ball", unit_sphere(), Material{}));
    auto* b = g->add(std::make_unique<Transform>("b", at(0, -2, 0) * glm::scale(glm::dmat4(1), glm::dvec3(2))));
    b->add(std::make_unique<Shape>("big", box(1, 1, 1), Material{}));
    std::vector<DrawItem> items;
    s.collect(items);
    ASSERT_EQ(items.size(), 2u);
    // The ball spans y 1..3 at x 10; the doubled box spans x 8..12, y -4..0.
    const Aabb& box_g = g->world_bounds().box;
    EXPECT_NEAR(box_g.min.x, 8, 1e-6);
    EXPECT_NEAR(box_g.max.x, 12, 1e-6);
    EXPECT_NEAR(box_g.min.y, -4, 1e-6);
    EXPECT_NEAR(box_g.max.y, 3, 1e-6);
    // The group's sphere holds both children's spheres.
    const BoundingSphere& sg = g->world_bounds().sphere;
    for (const DrawItem& it : items) {
        const double reach = glm::length(it.bounds.sphere.centre - sg.centre) + it.bounds.sphere.radius;
        EXPECT_LE(reach, sg.radius + 1e-9);
    }
    EXPECT_EQ(s.root().world_bounds().box.max.y, box_g.max.y);
    // World matrices compose parent first.
    EXPECT_NEAR(items[0].world[3].x, 10, 1e-12);
    EXPECT_NEAR(items[0].world[3].y, 2, 1e-12);
}

TEST(Scene, SwitchShowsOneAllOrNone) {
    Scene s;
    auto* sw = s.root().add(std::make_unique<Switch>("sw", 1));
    sw->add(std::make_unique<Shape>("zero", unit_sphere(), Material{}));
    auto* t = sw->add(std::make_unique<Transform>("one", at(5, 0, 0)));
    t->add(std::make_unique<Shape>("one", unit_sphere(), Material{}));
    std::vector<DrawItem> items;
    s.collect(items);
    ASSERT_EQ(items.size(), 1u);
    EXPECT_EQ(items[0].shape->name(), "one");
    EXPECT_NEAR(sw->world_bounds().box.min.x, 4, 1e-6);
    sw->set_which(Switch::kNone);
    s.collect(items);
    EXPECT_TRUE(items.empty());
    EXPECT_TRUE(sw->world_bounds().empty());
    sw->set_which(Switch::kAll);
    s.collect(items);
    EXPECT_EQ(items.size(), 2u);
}

TEST(Scene, BehavioursRunAtTheUpdateTime) {
    Scene s;
    auto* t = s.root().add(std::make_unique<Transform>("t"));
    s.add_behavior(std::make_unique<PositionInterpolator>(Alpha(-1, kNanosPerSecond), t, 0.0, 10.0));
    s.update(kNanosPerSecond / 10);
    EXPECT_NEAR(t->matrix()[3].x, 1.0, 1e-12);
}

TEST(Fog, Factors) {
    Fog f;
    f.mode = FogMode::linear;
    f.start = 10;
    f.end = 30;
    EXPECT_DOUBLE_EQ(fog_factor(f, 20), 0.5);
    EXPECT_DOUBLE_EQ(fog_factor(f, 5), 1.0);
    EXPECT_DOUBLE_EQ(fog_factor(f, 40), 0.0);
    f.mode = FogMode::exp;
    f.density = 0.1f;
    EXPECT_NEAR(fog_factor(f, 10), std::exp(-1.0), 1e-7);
    f.mode = FogMode::exp2;
    EXPECT_NEAR(fog_factor(f, 20), std::exp(-4.0), 1e-6);
}

// A 90 degree frustum (window +-0.1 at near 0.1) looking down -z from the origin.
const stereo::Frustum k90{-0.1, 0.1, -0.1, 0.1, 0.1, 100};

std::vector<DrawItem> items_for(Scene& s) {
    std::vector<DrawItem> items;
    s.collect(items);
    return items;
}

TEST(DepthRange, BoxInsideTheFrustum) {
    Scene s;
    s.root()
        .add(std::make_unique<Transform>("t", at(0, 0, -2.5)))
        ->add(std::make_unique<Shape>("b", box(0.5, 0.5, 0.5), Material{}));
    const auto r = visible_depth_range(items_for(s), glm::dmat4(1), k90);
    ASSERT_TRUE(r);
    EXPECT_NEAR(r->near_m, 2.0, 1e-9);
    EXPECT_NEAR(r->far_m, 3.0, 1e-9);
}

TEST(DepthRange, OnlyThePartInsideCounts) {
    // x from 2.5 to 5 at depth 2..3: at depth d the frustum reaches x = d, so only depths
    // 2.5..3 of the box are visible.
    Scene s;
    s.root()
        .add(std::make_unique<Transform>("t", at(3.75, 0, -2.5)))
        ->add(std::make_unique<Shape>("b", box(1.25, 0.1, 0.5), Material{}));
    const auto r = visible_depth_range(items_for(s), glm::dmat4(1), k90);
    ASSERT_TRUE(r);
    EXPECT_NEAR(r->near_m, 2.5, 1e-9);
    EXPECT_NEAR(r->far_m, 3.0, 1e-9);
}

TEST(DepthRange, GroundPlaneBelowTheEye) {
    // A slab 1 m below the eye, 100 m across: seen from depth 1 (where the bottom plane
    // y = -d meets it) to its far edge at 50 m.
    Scene s;
    s.root()
        .add(std::make_unique<Transform>("t", at(0, -1.005, 0)))
        ->add(std::make_unique<Shape>("ground", box(50, 0.005, 50), Material{}));
    const auto r = visible_depth_range(items_for(s), glm::dmat4(1), k90);
    ASSERT_TRUE(r);
    EXPECT_NEAR(r->near_m, 1.0, 1e-9);
    EXPECT_NEAR(r->far_m, 50.0, 1e-9);
}

TEST(DepthRange, EyeInsideABox) {
    // The frustum's near corners lie inside the box; the box's far faces cut it at 10 m.
    Scene s;
    s.root().add(std::make_unique<Shape>("room", box(10, 10, 10), Material{}));
    const auto r = visible_depth_range(items_for(s), glm::dmat4(1), k90);
    ASSERT_TRUE(r);
    EXPECT_NEAR(r->near_m, 0.1, 1e-9);
    EXPECT_NEAR(r->far_m, 10.0, 1e-9);
}

TEST(DepthRange, NothingVisible) {
    Scene s;
    s.root()
        .add(std::make_unique<Transform>("t", at(0, 0, 5)))  // behind the eye
        ->add(std::make_unique<Shape>("b", box(1, 1, 1), Material{}));
    EXPECT_FALSE(visible_depth_range(items_for(s), glm::dmat4(1), k90));
}

TEST(DepthRange, FollowsTheViewMatrix) {
    // The same box seen from an eye moved 1 m back: 1 m deeper.
    Scene s;
    s.root()
        .add(std::make_unique<Transform>("t", at(0, 0, -2.5)))
        ->add(std::make_unique<Shape>("b", box(0.5, 0.5, 0.5), Material{}));
    const auto r = visible_depth_range(items_for(s), at(0, 0, -1), k90);
    ASSERT_TRUE(r);
    EXPECT_NEAR(r->near_m, 3.0, 1e-9);
    EXPECT_NEAR(r->far_m, 4.0, 1e-9);
}

}  // namespace
}  // namespace vergence::runtime
