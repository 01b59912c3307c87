// Morph: blends at known weights against vertices worked out by hand; weights that do not
// sum to 1 (within Java 3D's 1e-4) and targets that do not correspond are refused.
#include <gtest/gtest.h>

#include <cmath>

#include "runtime/dynamic/morph.h"

using namespace vergence;
using namespace vergence::runtime;

namespace {

std::shared_ptr<const Mesh> tri(glm::vec3 a, glm::vec3 n, glm::vec4 c, glm::vec2 uv) {
    auto m = std::make_shared<Mesh>();
    for (int i = 0; i < 3; ++i) {
        Vertex v;
        v.position = a + glm::vec3(static_cast<float>(i), 0, 0);
        v.normal = n;
        v.color = c;
        v.uv = uv;
        m->vertices.push_back(v);
    }
    m->indices = {0, 1, 2};
    return m;
}

}  // namespace

TEST(Morph, BlendsPositionsNormalsColoursAndUvs) {
    auto m =
        Morph::create({tri({0, 0, 0}, {0, 0, 1}, {1, 0, 0, 1}, {0, 0}), tri({0, 4, 0}, {1, 0, 0}, {0, 0, 1, 1}, {1, 1}),
                       tri({0, 0, 8}, {0, 1, 0}, {0, 1, 0, 0}, {0, 1})});
    ASSERT_TRUE(m) << m.error().message;
    const double w[] = {0.5, 0.25, 0.25};
    ASSERT_TRUE(m->set_weights(w));
    const Vertex& v = m->mesh()->vertices[1];
    // Position: 0.5 (1,0,0) + 0.25 (1,4,0) + 0.25 (1,0,8) = (1, 1, 2).
    EXPECT_NEAR(v.position.x, 1.0, 1e-6);
    EXPECT_NEAR(v.position.y, 1.0, 1e-6);
    EXPECT_NEAR(v.position.z, 2.0, 1e-6);
    // Normal: (0.25, 0.25, 0.5) renormalized: / sqrt(0.375).
    const double l = std::sqrt(0.375);
    EXPECT_NEAR(v.normal.x, 0.25 / l, 1e-6);
    EXPECT_NEAR(v.normal.y, 0.25 / l, 1e-6);
    EXPECT_NEAR(v.normal.z, 0.5 / l, 1e-6);
    EXPECT_NEAR(v.color.r, 0.5, 1e-6);
    EXPECT_NEAR(v.color.g, 0.25, 1e-6);
    EXPECT_NEAR(v.color.b, 0.25, 1e-6);
    EXPECT_NEAR(v.color.a, 0.75, 1e-6);
    EXPECT_NEAR(v.uv.x, 0.25, 1e-6);
    EXPECT_NEAR(v.uv.y, 0.5, 1e-6);
    EXPECT_EQ(m->mesh()->revision, 1u);
}

TEST(Morph, WeightsMustSumToOneWithinJava3dsTolerance) {
    auto m = Morph::create(
        {tri({0, 0, 0}, {0, 0, 1}, {1, 1, 1, 1}, {0, 0}), tri({0, 1, 0}, {0, 0, 1}, {1, 1, 1, 1}, {0, 0})});
    ASSERT_TRUE(m);
    const double near[] = {0.50005, 0.5};  // off by 5e-5: accepted
    EXPECT_TRUE(m->set_weights(near));
    const double off[] = {0.5002, 0.5};  // off by 2e-4: refused
    auto s = m->set_weights(off);
    ASSERT_FALSE(s);
    EXPECT_NE(s.error().message.find("not 1 (within 1e-4)"), std::string::npos) << s.error().message;
    const double count[] = {1.0};
    EXPECT_FALSE(m->set_weights(count));
    EXPECT_NEAR(m->mesh()->vertices[0].position.y, 0.5, 1e-4);  // the last good weights stand
}

TEST(Morph, TargetsMustCorrespond) {
    auto a = tri({0, 0, 0}, {0, 0, 1}, {1, 1, 1, 1}, {0, 0});
    auto b = std::make_shared<Mesh>(*a);
    b->indices = {0, 2, 1};
    auto m = Morph::create({a, b});
    ASSERT_FALSE(m);
    EXPECT_EQ(m.error().message, "morph target 1 has other triangles than target 0");
    auto c = std::make_shared<Mesh>(*a);
    c->vertices.pop_back();
    EXPECT_FALSE(Morph::create({a, c}));
}

TEST(Morph, TheInterpolatorCrossFadesThroughTheTargets) {
    auto w = MorphInterpolator::weights_at(0.0, 3);
    EXPECT_EQ(w, (std::vector<double>{1, 0, 0}));
    w = MorphInterpolator::weights_at(0.75, 3);  // halfway from target 1 to 2
    EXPECT_NEAR(w[1], 0.5, 1e-12);
    EXPECT_NEAR(w[2], 0.5, 1e-12);
    w = MorphInterpolator::weights_at(1.0, 3);
    EXPECT_EQ(w, (std::vector<double>{0, 0, 1}));
}
