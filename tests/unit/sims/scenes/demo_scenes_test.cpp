#include <gtest/gtest.h>

#include "sims/scenes/demo_scenes.h"

namespace vergence::sims {
namespace {

const runtime::DrawItem* find(const std::vector<runtime::DrawItem>& items, const std::string& name) {
    for (const auto& it : items)
        if (it.shape->name() == name) return &it;
    return nullptr;
}

TEST(DemoScenes, EveryDemoBuildsAVisibleScene) {
    ASSERT_GE(demo_scenes().size(), 2u);
    for (const auto& d : demo_scenes()) {
        DemoScene demo = d.build();
        std::vector<runtime::DrawItem> items;
        demo.scene->collect(items);
        EXPECT_FALSE(items.empty()) << d.name;
        EXPECT_FALSE(demo.scene->root().world_bounds().empty()) << d.name;
        EXPECT_GT(demo.platform.world_units_per_metre, 0) << d.name;
        EXPECT_EQ(find_demo(d.name), &d);
    }
    EXPECT_EQ(find_demo("nope"), nullptr);
}

TEST(DemoScenes, HelicopterRotorTurnsAndTheHelicopterHovers) {
    DemoScene demo = build_helicopter();
    std::vector<runtime::DrawItem> items;
    demo.scene->update(0);
    demo.scene->collect(items);
    const glm::dmat4 blade0 = find(items, "blade a")->world;
    const double cabin_y0 = find(items, "cabin")->world[3].y;
    // The main rotor turns once in 1.5 s: a quarter turn after 0.375 s.
    demo.scene->update(375'000'000);
    demo.scene->collect(items);
    const glm::dmat4 blade1 = find(items, "blade a")->world;
    const glm::dvec3 x0 = glm::normalize(glm::dvec3(blade0[0])), x1 = glm::normalize(glm::dvec3(blade1[0]));
    EXPECT_NEAR(glm::dot(x0, x1), 0.0, 1e-9);
    EXPECT_NEAR(std::abs(x1.z), 1.0, 1e-9);
    demo.scene->update(1'500'000'000);  // halfway up the 3 s hover ramp
    demo.scene->collect(items);
    EXPECT_GT(find(items, "cabin")->world[3].y, cabin_y0 + 0.2);
}

TEST(DemoScenes, LandscapeHasFogAndOneSurface) {
    DemoScene demo = build_landscape();
    EXPECT_EQ(demo.scene->fog.mode, runtime::FogMode::exp2);
    std::vector<runtime::DrawItem> items;
    demo.scene->collect(items);
    ASSERT_EQ(items.size(), 1u);
    EXPECT_GT(items[0].shape->mesh()->triangle_count(), 10'000u);
}

}  // namespace
}  // namespace vergence::sims
