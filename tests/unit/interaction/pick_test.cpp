// Picking against independent numbers: rays at boxes placed with a rotation, the hit worked
// out by the slab method in the box's frame; sorted hits, faces, layer masks; the mirror
// following the scene; a skinned model picked at its pose, the expected hit from
// Moller-Trumbore over tests/reference/gltf_skin.py's posed vertices.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>

#include <glm/gtc/matrix_transform.hpp>
#include <nlohmann/json.hpp>

#include "interaction/pick_rays.h"
#include "interaction/pick_world.h"
#include "runtime/gltf/gltf_scene.h"
#include "runtime/scene/shapes.h"
#include "tests/support/process.h"

using namespace vergence;
using namespace vergence::interaction;
using namespace vergence::runtime;

namespace {

// The ray's entry into a box of half-extents h under world matrix m (rotation and
// translation): slabs in the box's frame. Returns t and the world normal of the face.
std::optional<std::pair<double, glm::dvec3>> slab(const glm::dmat4& m, const glm::dvec3& h, const Ray& r) {
    const glm::dmat4 inv = glm::inverse(m);
    const glm::dvec3 o(inv * glm::dvec4(r.origin, 1)), d(inv * glm::dvec4(glm::normalize(r.direction), 0));
    double t0 = -1e300, t1 = 1e300;
    int axis = -1;
    double sign = 0;
    for (int a = 0; a < 3; ++a) {
        if (std::abs(d[a]) < 1e-15) {
            if (std::abs(o[a]) > h[a]) return std::nullopt;
            continue;
        }
        double ta = (-h[a] - o[a]) / d[a], tb = (h[a] - o[a]) / d[a];
        double s = -1;
        if (ta > tb) std::swap(ta, tb), s = 1;
        if (ta > t0) t0 = ta, axis = a, sign = s;
        t1 = std::min(t1, tb);
    }
    if (t0 > t1 || t1 < 0 || axis < 0) return std::nullopt;
    glm::dvec3 n(0.0);
    n[axis] = sign;
    return std::pair{t0, glm::normalize(glm::dvec3(m * glm::dvec4(n, 0)))};
}

struct BoxScene {
    Scene scene;
    std::vector<Transform*> places;
    std::vector<Shape*> shapes;
    Shape* add(const std::string& name, const glm::dvec3& h, const glm::dmat4& m) {
        Transform* t = scene.root().add(std::make_unique<Transform>(name, m));
        places.push_back(t);
        shapes.push_back(
            t->add(std::make_unique<Shape>(name, std::make_shared<const Mesh>(make_box(h.x, h.y, h.z)), Material{})));
        return shapes.back();
    }
};

glm::dmat4 placed(glm::dvec3 at, double yaw_deg, double pitch_deg = 0) {
    return glm::translate(glm::dmat4(1.0), at) *
           glm::rotate(glm::dmat4(1.0), glm::radians(yaw_deg), glm::dvec3(0, 1, 0)) *
           glm::rotate(glm::dmat4(1.0), glm::radians(pitch_deg), glm::dvec3(1, 0, 0));
}

}  // namespace

TEST(Pick, RaysAtRotatedBoxesHitWhereTheSlabsSay) {
    BoxScene s;
    const glm::dvec3 h(1.0, 0.5, 0.75);
    const glm::dmat4 m = placed({0.3, 0.2, -10}, 30, 10);
    s.add("box", h, m);
    PickWorld world;
    world.sync(s.scene);
    for (const Ray& r :
         {Ray{{0, 0, 0}, {0, 0, -1}}, Ray{{0.5, 0.5, 1}, {0.02, -0.03, -1}}, Ray{{-6, 0.4, -9}, {1, 0, -0.2}}}) {
        const auto want = slab(m, h, r);
        ASSERT_TRUE(want);
        const auto hits = world.pick(r);
        ASSERT_EQ(hits.size(), 1u);
        EXPECT_EQ(hits[0].node, "box");
        EXPECT_NEAR(hits[0].distance, want->first, 1e-5);
        const glm::dvec3 p = r.origin + want->first * glm::normalize(r.direction);
        EXPECT_NEAR(glm::distance(hits[0].point, p), 0, 1e-5);
        EXPECT_NEAR(glm::distance(hits[0].normal, want->second), 0, 1e-6);
        EXPECT_GE(hits[0].triangle, 0);
        EXPECT_LT(hits[0].triangle, 12);
        EXPECT_FALSE(hits[0].back_face);
    }
    EXPECT_TRUE(world.pick({{0, 10, -10}, {0, 1, 0}}).empty());  // pointing away
}

TEST(Pick, AllHitsSortedFacesAndLayers) {
    BoxScene s;
    s.add("far", {1, 1, 1}, placed({0, 0, -20}, 0));
    s.add("near", {1, 1, 1}, placed({0, 0, -10}, 0));
    PickWorld world;
    world.sync(s.scene);
    PickOptions all;
    all.all = true;
    auto hits = world.pick({{0, 0, 0}, {0, 0, -1}}, all);
    // Closed single-sided boxes: only the faces towards the ray, nearest first.
    ASSERT_EQ(hits.size(), 2u);
    EXPECT_EQ(hits[0].node, "near");
    EXPECT_NEAR(hits[0].distance, 9, 1e-6);
    EXPECT_EQ(hits[1].node, "far");
    EXPECT_NEAR(hits[1].distance, 19, 1e-6);
    all.both_sides = true;
    hits = world.pick({{0, 0, 0}, {0, 0, -1}}, all);
    ASSERT_EQ(hits.size(), 4u);  // in and out of each
    EXPECT_NEAR(hits[1].distance, 11, 1e-6);
    EXPECT_TRUE(hits[1].back_face);
    EXPECT_NEAR(hits[1].normal.z, -1, 1e-9);  // the far face's own normal, facing away
    // Layers: the near box on layer 2 only.
    s.shapes[1]->set_layers(2);
    PickOptions layer1;
    layer1.layers = 1;
    hits = world.pick({{0, 0, 0}, {0, 0, -1}}, layer1);
    ASSERT_EQ(hits.size(), 1u);
    EXPECT_EQ(hits[0].node, "far");
    // A two-sided material is hit from behind whatever the option.
    Material two;
    two.two_sided = true;
    s.shapes[0]->set_material(two);
    PickOptions front;
    front.all = true;
    hits = world.pick({{0, 0, -20}, {0, 0, -1}}, front);  // from inside the far box
    ASSERT_EQ(hits.size(), 1u);
    EXPECT_TRUE(hits[0].back_face);
}

TEST(Pick, TheMirrorFollowsTheScene) {
    BoxScene s;
    s.add("a", {1, 1, 1}, placed({0, 0, -10}, 0));
    auto* sw = s.scene.root().add(std::make_unique<Switch>("switch"));
    sw->add(std::make_unique<Shape>("b", std::make_shared<const Mesh>(make_box(1, 1, 1)), Material{}));
    PickWorld world;
    world.sync(s.scene);
    EXPECT_EQ(world.objects(), 2u);
    const Ray down{{0, 0, 0}, {0, 0, -1}};
    EXPECT_EQ(world.pick(down).at(0).node, "a");
    // Moved: hit at its new place, refitted rather than rebuilt.
    const auto rebuilds = world.rebuilds();
    s.places[0]->set_matrix(placed({0, 0, -5}, 45));
    world.sync(s.scene);
    auto hits = world.pick(down);
    ASSERT_EQ(hits.size(), 1u);
    EXPECT_NEAR(hits[0].distance, 5 - std::sqrt(2.0), 1e-5);  // a cube turned 45 degrees: its edge first
    EXPECT_EQ(world.rebuilds(), rebuilds);
    EXPECT_EQ(world.refits(), 1u);
    // Switched off: gone from the mirror. b sits at the origin, so the ray starts inside it
    // and, single-sided, does not hit it.
    sw->set_which(Switch::kNone);
    world.sync(s.scene);
    EXPECT_EQ(world.objects(), 1u);
    sw->set_which(Switch::kAll);
    world.sync(s.scene);
    EXPECT_EQ(world.objects(), 2u);
    EXPECT_EQ(world.pick({{0, 0, 3}, {0, 0, -1}}).at(0).node, "b");
}

TEST(Pick, ByBoundsHitsTheBoundingSphere) {
    BoxScene s;
    s.add("box", {1, 1, 1}, placed({0, 0, -10}, 0));
    PickWorld world;
    world.sync(s.scene);
    PickOptions b;
    b.precision = PickOptions::Precision::bounds;
    const auto hits = world.pick({{0, 0, 0}, {0, 0, -1}}, b);
    ASSERT_EQ(hits.size(), 1u);
    EXPECT_NEAR(hits[0].distance, 10 - std::sqrt(3.0), 1e-9);  // the sphere around a unit cube
    EXPECT_EQ(hits[0].triangle, -1);
}

// SimpleSkin at 1.25 s: the expected hit from the reference's posed vertices.
TEST(Pick, ASkinnedModelIsPickedAtItsPose) {
    auto model = GltfModel::load(test::source_dir() + "/tests/data/gltf/SimpleSkin.gltf");
    ASSERT_TRUE(model);
    const auto indices = model->meshes[0].primitives[0].indices;
    Scene scene;
    GltfSceneOptions o;
    o.clip = 0;
    auto* animator = GltfAnimator::add(scene, scene.root(), std::make_shared<const GltfModel>(std::move(*model)), o);
    animator->pose_at(1.25);
    std::ifstream in(test::source_dir() + "/tests/data/gltf/SimpleSkin.clip0.t1.25.json");
    const auto ref = nlohmann::json::parse(in)["meshes"][0]["positions"];
    auto vertex = [&](std::uint32_t i) {
        return glm::dvec3(ref[3 * i].get<double>(), ref[3 * i + 1].get<double>(), ref[3 * i + 2].get<double>());
    };
    PickWorld world;
    world.sync(scene);
    for (const Ray& r : {Ray{{0.1, 1.2, 3}, {0, 0, -1}}, Ray{{-0.4, 0.6, 2}, {0.05, 0.1, -1}}}) {
        // Moller-Trumbore over every triangle (front faces: the material is single-sided).
        double best = 1e300;
        int best_tri = -1;
        const glm::dvec3 d = glm::normalize(r.direction);
        for (std::size_t t = 0; t < indices.size() / 3; ++t) {
            const glm::dvec3 a = vertex(indices[3 * t]), b = vertex(indices[3 * t + 1]), c = vertex(indices[3 * t + 2]);
            const glm::dvec3 e1 = b - a, e2 = c - a, p = glm::cross(d, e2);
            const double det = glm::dot(e1, p);
            if (det <= 1e-12) continue;  // parallel or from behind
            const glm::dvec3 s = r.origin - a;
            const double u = glm::dot(s, p) / det;
            const glm::dvec3 q = glm::cross(s, e1);
            const double v = glm::dot(d, q) / det, dist = glm::dot(e2, q) / det;
            if (u < 0 || v < 0 || u + v > 1 || dist < 0) continue;
            if (dist < best) best = dist, best_tri = static_cast<int>(t);
        }
        ASSERT_GE(best_tri, 0) << "the test's ray misses";
        const auto hits = world.pick(r);
        ASSERT_EQ(hits.size(), 1u);
        EXPECT_NEAR(hits[0].distance, best, 1e-3);
        EXPECT_EQ(hits[0].triangle, best_tri);
    }
    // A new pose: the BVH is refitted once, when a pick needs it, not on sync.
    const auto refits = world.refits();
    animator->pose_at(0.0);
    world.sync(scene);
    EXPECT_EQ(world.refits(), refits);
    (void)world.pick({{0.1, 1.2, 3}, {0, 0, -1}});
    EXPECT_EQ(world.refits(), refits + 1);
    (void)world.pick({{0.1, 1.2, 3}, {0, 0, -1}});
    EXPECT_EQ(world.refits(), refits + 1);
}

// Navigation: a capsule of radius 0.3 walking into a wall (x from 0 to 1) stops 0.3 short
// of it; walking at 45 degrees it slides along the wall the whole of its z motion.
TEST(Navigation, AWalkIntoAWallStopsThereAndSlidesAlongIt) {
    BoxScene s;
    s.add("wall", {0.5, 3, 10}, placed({0.5, 0, 0}, 0));
    PickWorld world;
    world.sync(s.scene);
    const glm::dvec3 straight = world.slide({-2, 0, 0}, {5, 0, 0}, 0.3, 1.0);
    EXPECT_NEAR(straight.x, -0.3, 1e-3);
    EXPECT_NEAR(straight.z, 0.0, 1e-9);
    const glm::dvec3 slid = world.slide({-2, 0, 0}, {3, 0, 3}, 0.3, 1.0);
    EXPECT_NEAR(slid.x, -0.3, 1e-3);
    EXPECT_NEAR(slid.z, 3.0, 1e-3);  // the motion along the wall is kept
    // Nothing in the way: the whole motion.
    const glm::dvec3 free = world.slide({-2, 0, 0}, {-1, 0, 2}, 0.3, 1.0);
    EXPECT_NEAR(glm::distance(free, glm::dvec3(-3, 0, 2)), 0, 1e-9);
}

// Mouse rays from the centre eye through the cursor's point on the physical screen: the
// same screen point in every output mode (the pixel that shows it differs) picks the same
// hit; a box straight behind the screen's centre is hit at the distance the rig gives.
TEST(PickRays, TheSameScreenPointPicksTheSameHitInEveryMode) {
    BoxScene s;
    s.add("box", {0.05, 0.05, 0.05}, placed({0.06, -0.03, -0.5}, 20));
    PickWorld world;
    world.sync(s.scene);
    const stereo::Screen screen = stereo::centred_screen(0.6, 0.3375);
    const glm::dvec3 eye(0.0, 0.0, 0.65);
    runtime::ViewPlatform platform;  // world = tracking
    // The screen point on the line from the eye to the box's centre: the screen (z = 0) is
    // crossed at 0.65 / 1.15 of the way from the eye to (0.06, -0.03, -0.5).
    const double f = 0.65 / 1.15;
    const glm::dvec2 uv(0.5 + 0.06 * f / 0.6, 0.5 - 0.03 * f / 0.3375);
    const auto want = world.pick(mouse_ray(screen, eye, uv, platform));
    ASSERT_EQ(want.size(), 1u);
    EXPECT_EQ(want[0].node, "box");
    const stereo::Extent eye_size{960, 540};
    for (stereo::OutputMode m :
         {stereo::OutputMode::mono, stereo::OutputMode::anaglyph, stereo::OutputMode::side_by_side,
          stereo::OutputMode::side_by_side_half, stereo::OutputMode::top_bottom, stereo::OutputMode::row_interlaced,
          stereo::OutputMode::checkerboard}) {
        const stereo::Extent window = stereo::composed_extent(m, eye_size);
        // The pixel that shows uv in this mode (the right eye's half for the split modes).
        glm::dvec2 px(uv.x * window.width - 0.5, (1 - uv.y) * window.height - 0.5);
        if (m == stereo::OutputMode::side_by_side || m == stereo::OutputMode::side_by_side_half)
            px.x = (0.5 + uv.x / 2) * window.width - 0.5;
        if (m == stereo::OutputMode::top_bottom) px.y = (1 - uv.y) / 2 * window.height - 0.5;
        const glm::dvec2 back = screen_point(m, window, px);
        EXPECT_NEAR(back.x, uv.x, 1e-9) << stereo::mode_name(m);
        EXPECT_NEAR(back.y, uv.y, 1e-9) << stereo::mode_name(m);
        const auto hits = world.pick(mouse_ray(screen, eye, back, platform));
        ASSERT_EQ(hits.size(), 1u);
        EXPECT_NEAR(hits[0].distance, want[0].distance, 1e-9);
    }
    // A cursor beside the box (72 mm to its right on the screen): missed by the ray, caught
    // by a cone of 0.12 rad.
    const glm::dvec2 off(uv.x + 0.12, uv.y);
    const Ray miss = mouse_ray(screen, eye, off, platform);
    EXPECT_TRUE(world.pick(miss).empty());
    EXPECT_FALSE(pick_cone(world, miss, 0.12).empty());
}
