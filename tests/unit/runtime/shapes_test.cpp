// Shapes: unit normals that agree with the winding and point outwards, the right extents,
// and the function surface against the textbook function's own gradient.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>

#include <glm/geometric.hpp>

#include "runtime/scene/shapes.h"

namespace vergence::runtime {
namespace {

// Every vertex normal is unit length, and every triangle's geometric normal (from its
// counter-clockwise winding) agrees with its vertices' normals.
void check_normals_and_winding(const Mesh& m, const char* what) {
    ASSERT_FALSE(m.indices.empty()) << what;
    ASSERT_EQ(m.indices.size() % 3, 0u) << what;
    for (const Vertex& v : m.vertices) ASSERT_NEAR(glm::length(v.normal), 1.0f, 1e-5f) << what;
    for (std::size_t i = 0; i < m.indices.size(); i += 3) {
        const Vertex& a = m.vertices[m.indices[i]];
        const Vertex& b = m.vertices[m.indices[i + 1]];
        const Vertex& c = m.vertices[m.indices[i + 2]];
        const glm::vec3 face = glm::cross(b.position - a.position, c.position - a.position);
        if (glm::length(face) < 1e-9f) continue;  // degenerate pole triangles carry no facing
        const glm::vec3 avg = a.normal + b.normal + c.normal;
        ASSERT_GT(glm::dot(face, avg), 0.0f) << what << " triangle " << i / 3;
    }
}

// Normals point away from `inside(p)`, the nearest interior point.
void check_outward(const Mesh& m, const std::function<glm::vec3(glm::vec3)>& inside, const char* what) {
    for (const Vertex& v : m.vertices) {
        const glm::vec3 out = v.position - inside(v.position);
        if (glm::length(out) < 1e-6f) continue;
        ASSERT_GT(glm::dot(out, v.normal), 0.0f) << what;
    }
}

TEST(Shapes, Box) {
    const Mesh m = make_box(1, 2, 3);
    check_normals_and_winding(m, "box");
    EXPECT_EQ(m.triangle_count(), 12u);
    const Aabb b = m.bounds();
    EXPECT_FLOAT_EQ(b.max.x, 1);
    EXPECT_FLOAT_EQ(b.min.y, -2);
    EXPECT_FLOAT_EQ(b.max.z, 3);
    check_outward(
        m, [](glm::vec3) { return glm::vec3(0); }, "box");
}

TEST(Shapes, Sphere) {
    const Mesh m = make_sphere(2.0, 24, 12);
    check_normals_and_winding(m, "sphere");
    for (const Vertex& v : m.vertices) {
        EXPECT_NEAR(glm::length(v.position), 2.0f, 1e-5f);
        EXPECT_NEAR(glm::dot(v.normal, glm::normalize(v.position)), 1.0f, 1e-5f);
    }
    EXPECT_EQ(m.triangle_count(), 2u * 24 * 12 - 2 * 24);  // quads, minus one triangle per pole
}

TEST(Shapes, CylinderAndCone) {
    const Mesh c = make_cylinder(0.5, 2.0, 16);
    check_normals_and_winding(c, "cylinder");
    check_outward(
        c, [](glm::vec3 p) { return glm::vec3(0, std::clamp(p.y, -0.999f, 0.999f), 0); }, "cylinder");
    EXPECT_FLOAT_EQ(c.bounds().max.y, 1.0f);
    const Mesh k = make_cone(0.5, 2.0, 16);
    check_normals_and_winding(k, "cone");
    check_outward(
        k, [](glm::vec3 p) { return glm::vec3(0, std::clamp(p.y, -0.999f, 0.5f), 0); }, "cone");
    // The side normal leans up by the slope: atan(r / h) from the horizontal.
    const glm::vec3 n = k.vertices[0].normal;
    EXPECT_NEAR(n.y / std::hypot(n.x, n.z), 0.5 / 2.0, 1e-5);
}

TEST(Shapes, Torus) {
    const Mesh m = make_torus(2.0, 0.5, 32, 16);
    check_normals_and_winding(m, "torus");
    // Outward from the tube's centre circle.
    check_outward(
        m, [](glm::vec3 p) { return glm::normalize(glm::vec3(p.x, 0, p.z)) * 2.0f; }, "torus");
    EXPECT_NEAR(m.bounds().max.x, 2.5f, 1e-5f);
    EXPECT_NEAR(m.bounds().max.y, 0.5f, 1e-5f);
}

TEST(Shapes, TextbookFunctionSurface) {
    // z = x sin(7x) cos(4y); gradient by hand: dz/dx = sin(7x) cos(4y) + 7x cos(7x) cos(4y),
    // dz/dy = -4x sin(7x) sin(4y).
    FunctionSurface s;
    s.f = [](double x, double y) { return x * std::sin(7 * x) * std::cos(4 * y); };
    s.nx = 40;
    s.ny = 30;
    const Mesh m = make_function_surface(s);  // normals by central differences
    ASSERT_EQ(m.vertices.size(), 41u * 31u);
    EXPECT_EQ(m.triangle_count(), 2u * 40 * 30);
    check_normals_and_winding(m, "surface");
    for (const Vertex& v : m.vertices) {
        const double x = v.position.x, y = v.position.y;
        ASSERT_NEAR(v.position.z, x * std::sin(7 * x) * std::cos(4 * y), 1e-6);
        const double gx = std::sin(7 * x) * std::cos(4 * y) + 7 * x * std::cos(7 * x) * std::cos(4 * y);
        const double gy = -4 * x * std::sin(7 * x) * std::sin(4 * y);
        const glm::dvec3 n = glm::normalize(glm::dvec3(-gx, -gy, 1));
        ASSERT_NEAR(v.normal.x, n.x, 1e-4);
        ASSERT_NEAR(v.normal.y, n.y, 1e-4);
        ASSERT_NEAR(v.normal.z, n.z, 1e-4);
    }
    EXPECT_FLOAT_EQ(m.vertices.front().position.x, -1.0f);
    EXPECT_FLOAT_EQ(m.vertices.back().position.y, 1.0f);
}

}  // namespace
}  // namespace vergence::runtime
