// Particles, level of detail and billboards against numbers worked out independently: the
// emitter's equations replayed here with their own SplitMix64 and the closed-form motion
// under gravity and drag; LOD levels across each threshold with the hysteresis band; a
// billboard's normal toward the eye.
#include <gtest/gtest.h>

#include <cmath>
#include <map>

#include <glm/geometric.hpp>
#include <glm/gtc/matrix_transform.hpp>

#include "runtime/effects/billboard.h"
#include "runtime/effects/lod.h"
#include "runtime/effects/particles.h"
#include "runtime/scene/scene.h"
#include "runtime/scene/shapes.h"

using namespace vergence;
using namespace vergence::runtime;

namespace {

constexpr double kDt = 1.0 / 128;  // exact in binary: births per step come out whole

// SplitMix64 as Vigna publishes it (splitmix64.c), and the draws the emitter documents.
struct Draws {
    std::uint64_t x;
    double u() {
        std::uint64_t z = (x += 0x9e3779b97f4a7c15ull);
        z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
        z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
        return static_cast<double>((z ^ (z >> 31)) >> 11) / 9007199254740992.0;
    }
    double r() { return 2 * u() - 1; }
};

struct Birth {
    int step;  // born at the end of this step (1-based)
    glm::dvec3 v0;
    double life;
};

// Replays the emitter for `steps` steps: every birth with its step, velocity and life.
std::vector<Birth> replay_emitter(const EmitterParams& e, std::uint64_t seed, int steps) {
    Draws d{seed};
    std::vector<Birth> births;
    double carry = 0;
    const glm::dvec3 dir = glm::normalize(glm::dvec3(e.direction));
    const glm::dvec3 a =
        glm::normalize(glm::cross(dir, std::abs(dir.y) < 0.9 ? glm::dvec3(0, 1, 0) : glm::dvec3(1, 0, 0)));
    const glm::dvec3 b = glm::cross(dir, a);
    for (int s = 1; s <= steps; ++s) {
        const double wanted = carry + std::max(0.0, (e.rate + d.r() * e.rate_variance) * kDt);
        const int n = static_cast<int>(std::floor(wanted));
        carry = wanted - n;
        for (int k = 0; k < n; ++k) {
            const double speed = e.speed + d.r() * e.speed_variance;
            const double ct = 1 - (1 - std::cos(e.spread)) * d.u();
            const double phi = 2 * M_PI * d.u();
            const double life = e.lifetime + d.r() * e.lifetime_variance;
            d.r();  // size
            const double st = std::sqrt(1 - ct * ct);
            births.push_back({s, speed * (a * (st * std::cos(phi)) + b * (st * std::sin(phi)) + dir * ct), life});
        }
    }
    return births;
}

// Where a particle is after time tau from p0 with v0 under gravity g and drag k: the
// solution of dv/dt = g - k v.
glm::dvec3 closed_form(glm::dvec3 p0, glm::dvec3 v0, glm::dvec3 g, double k, double tau) {
    if (k == 0) return p0 + v0 * tau + g * (tau * tau / 2);
    const double f = (1 - std::exp(-k * tau)) / k;
    return p0 + v0 * f + g * ((tau - f) / k);
}

}  // namespace

// 640 particles per second at 128 steps per second: 5 per step. A particle's age after m
// steps is m / 128; it dies at the first m with m / 128 >= 0.105: m = 14 (13.44 rounded
// up). After step N the living are those born at steps N - 13 .. N: 14 steps of 5 = 70.
TEST(Particles, CountsFollowTheRateAndTheLifetime) {
    EmitterParams e;
    e.rate = 640;
    e.lifetime = 0.105;
    ParticleSystem s(e, 7);
    for (int i = 0; i < 5; ++i) s.step(kDt);
    EXPECT_EQ(s.count(), 25u);
    for (int i = 5; i < 100; ++i) s.step(kDt);
    EXPECT_EQ(s.born(), 500u);
    EXPECT_EQ(s.count(), 70u);
}

// With every variance on, drag and a cone: each living particle where the replayed
// emitter and the closed form put it, and exactly the ones the replay says are alive.
TEST(Particles, PositionsEqualTheEmittersEquationsInClosedForm) {
    EmitterParams e;
    e.position = {0.5f, 1.0f, -2.0f};
    e.rate = 900;
    e.rate_variance = 400;
    e.direction = {0.2f, 1.0f, 0.1f};
    e.spread = 0.4;
    e.speed = 3;
    e.speed_variance = 1;
    e.lifetime = 0.6;
    e.lifetime_variance = 0.25;
    e.gravity = {0, -9.81f, 0};
    e.drag = 1.5;
    const std::uint64_t seed = 2024;
    constexpr int kSteps = 90;
    ParticleSystem s(e, seed);
    for (int i = 0; i < kSteps; ++i) s.step(kDt);
    const auto births = replay_emitter(e, seed, kSteps);
    ASSERT_EQ(s.born(), births.size());
    std::size_t alive = 0;
    for (const Birth& b : births) alive += (kSteps - b.step) * kDt < static_cast<float>(b.life) ? 1 : 0;
    ASSERT_EQ(s.count(), alive);
    const ParticleArrays& p = s.particles();
    double worst = 0;
    for (std::size_t i = 0; i < s.count(); ++i) {
        const Birth& b = births[p.id[i]];
        const glm::dvec3 want =
            closed_form(glm::dvec3(e.position), b.v0, glm::dvec3(e.gravity), e.drag, (kSteps - b.step) * kDt);
        worst = std::max(worst, glm::length(glm::dvec3(p.x[i], p.y[i], p.z[i]) - want));
        // Inside the cone about the direction.
        const glm::dvec3 v0 = b.v0;
        EXPECT_LE(std::acos(glm::dot(glm::normalize(v0), glm::normalize(glm::dvec3(e.direction)))), e.spread + 1e-9);
    }
    EXPECT_LT(worst, 1e-4);
    EXPECT_GT(s.count(), 100u);
}

TEST(Particles, TheSameSeedGivesTheSameParticles) {
    EmitterParams e;
    e.rate = 3000;
    e.rate_variance = 1000;
    e.speed_variance = 0.5;
    auto run = [&](std::uint64_t seed) {
        ParticleSystem s(e, seed);
        for (int i = 0; i < 60; ++i) s.step(kDt);
        return s.particles().x;
    };
    EXPECT_EQ(run(5), run(5));
    EXPECT_NE(run(5), run(6));
}

TEST(Particles, ColourFadesFromBirthToDeath) {
    EmitterParams e;
    e.rate = 128;  // one per step
    e.lifetime = 1;
    e.birth_color = {1, 1, 0.5f, 1};
    e.death_color = {1, 0, 0, 0};
    ParticleSystem s(e, 1);
    for (int i = 0; i < 33; ++i) s.step(kDt);
    // The first particle is 32 steps old: a quarter of its life.
    for (std::size_t i = 0; i < s.count(); ++i)
        if (s.particles().id[i] == 0) {
            const glm::vec4 c = s.color(i);
            EXPECT_NEAR(c.g, 0.75, 1e-6);
            EXPECT_NEAR(c.a, 0.75, 1e-6);
        }
}

// Thresholds 5, 10, 20 with 10 % hysteresis: moving out, the level steps up past 5.5, 11
// and 22; moving in, down below 18, 9 and 4.5.
TEST(DistanceLod, LevelsAcrossEachThresholdWithHysteresis) {
    Switch sw("lod");
    DistanceLod lod(&sw, {5, 10, 20}, 0.1);
    EXPECT_EQ(lod.select(7), 1);  // the first choice: the plain rule
    DistanceLod out(&sw, {5, 10, 20}, 0.1);
    std::vector<std::pair<double, int>> changes;
    int level = out.select(0);
    for (double d = 0; d <= 30; d += 0.01)
        if (int l = out.select(d); l != level) changes.push_back({d, level = l});
    ASSERT_EQ(changes.size(), 3u);
    EXPECT_NEAR(changes[0].first, 5.5, 0.011);
    EXPECT_NEAR(changes[1].first, 11, 0.011);
    EXPECT_NEAR(changes[2].first, 22, 0.011);
    EXPECT_EQ(level, 3);
    changes.clear();
    for (double d = 30; d >= 0; d -= 0.01)
        if (int l = out.select(d); l != level) changes.push_back({d, level = l});
    ASSERT_EQ(changes.size(), 3u);
    EXPECT_NEAR(changes[0].first, 18, 0.011);
    EXPECT_NEAR(changes[1].first, 9, 0.011);
    EXPECT_NEAR(changes[2].first, 4.5, 0.011);
    // Standing in the band, it keeps the level it came with.
    EXPECT_EQ(out.select(5.2), 0);
}

// The centre eye decides, through the switch's world position (8 away, under a transform).
TEST(DistanceLod, TheCentreEyeSetsTheSwitch) {
    Scene scene;
    Transform* t =
        scene.root().add(std::make_unique<Transform>("at", glm::translate(glm::dmat4(1.0), glm::dvec3(0, 0, -8))));
    Switch* sw = t->add(std::make_unique<Switch>("lod"));
    for (int i = 0; i < 4; ++i) sw->add(std::make_unique<Group>("level"));
    scene.add_view_behavior(std::make_unique<DistanceLod>(sw, std::vector<double>{5, 10, 20}));
    Viewer v;
    scene.update_view(v);
    EXPECT_EQ(sw->which(), 1);
    v.eye = {0, 0, 5};  // 13 away
    scene.update_view(v);
    EXPECT_EQ(sw->which(), 2);
}

// About the y axis: after the eye moves anywhere, the billboard's normal (+z) is horizontal
// and points at the eye's horizontal direction; about a point it points at the eye itself.
TEST(Billboard, NormalPointsAtTheCentreEye) {
    Scene scene;
    Transform* parent = scene.root().add(std::make_unique<Transform>(
        "parent", glm::rotate(glm::translate(glm::dmat4(1.0), glm::dvec3(1, 2, 3)), 0.4, glm::dvec3(0, 1, 0))));
    Transform* axis = parent->add(std::make_unique<Transform>("axis"));
    Transform* point = parent->add(std::make_unique<Transform>("point"));
    Billboard about_axis(axis, {0.5, 0, 0});
    Billboard about_point(point, {0, 1, 0}, Billboard::Mode::rotate_about_point);
    const glm::dvec3 eyes[] = {{0, 0, 10}, {7, 5, -2}, {-3, -4, 1}, {2, 9, 8}};
    for (const glm::dvec3& e : eyes) {
        Viewer v;
        v.eye = e;
        about_axis.update_view(v);
        about_point.update_view(v);
        const glm::dmat4 wa = world_matrix(*axis), wp = world_matrix(*point);
        const glm::dvec3 na = glm::normalize(glm::dvec3(wa[2])), np = glm::normalize(glm::dvec3(wp[2]));
        // The parent turns about y, so the axis stays world y.
        glm::dvec3 to = e - glm::dvec3(wa[3]);
        to.y = 0;
        EXPECT_NEAR(na.y, 0, 1e-12);
        EXPECT_LT(std::acos(std::min(1.0, glm::dot(na, glm::normalize(to)))), 1e-6);
        EXPECT_LT(std::acos(std::min(1.0, glm::dot(np, glm::normalize(e - glm::dvec3(wp[3]))))), 1e-6);
        // The point billboard's up stays in the plane of the viewer's up and its normal.
        EXPECT_NEAR(glm::dot(glm::dvec3(wp[0]), glm::dvec3(0, 1, 0)), 0, 1e-9);
    }
}

// A constant screen size: 40 pixels for a unit at 1000 pixels per radian, 10 away: a scale
// of 40 * 10 / 1000 = 0.4 units; twice as far, twice the scale.
TEST(Billboard, ConstantScreenSizeScalesWithDistance) {
    Scene scene;
    Transform* t = scene.root().add(std::make_unique<Transform>("label"));
    Billboard b(t, {0, 0, 0}, Billboard::Mode::rotate_about_point);
    b.set_screen_size(40);
    Viewer v;
    v.pixels_per_radian = 1000;
    v.eye = {0, 0, 10};
    b.update_view(v);
    EXPECT_NEAR(glm::length(glm::dvec3(t->matrix()[0])), 0.4, 1e-12);
    v.eye = {0, 0, 20};
    b.update_view(v);
    EXPECT_NEAR(glm::length(glm::dvec3(t->matrix()[0])), 0.8, 1e-12);
}
