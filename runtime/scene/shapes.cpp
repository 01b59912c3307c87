#include "runtime/scene/shapes.h"

#include <cmath>
#include <numbers>

#include <glm/geometric.hpp>

namespace vergence::runtime {
namespace {

constexpr double kTau = 2.0 * std::numbers::pi;

std::uint32_t add_vertex(Mesh& m, const glm::dvec3& p, const glm::dvec3& n) {
    m.vertices.push_back({glm::vec3(p), glm::vec3(glm::normalize(n)), glm::vec4(1.0f)});
    return static_cast<std::uint32_t>(m.vertices.size() - 1);
}

void add_triangle(Mesh& m, std::uint32_t a, std::uint32_t b, std::uint32_t c) {
    m.indices.insert(m.indices.end(), {a, b, c});
}

void add_quad(Mesh& m, std::uint32_t a, std::uint32_t b, std::uint32_t c, std::uint32_t d) {
    add_triangle(m, a, b, c);
    add_triangle(m, a, c, d);
}

// A disc at height y facing +y (up = true) or -y, as a triangle fan.
void add_cap(Mesh& m, double radius, double y, int slices, bool up) {
    const glm::dvec3 n{0, up ? 1 : -1, 0};
    const std::uint32_t centre = add_vertex(m, {0, y, 0}, n);
    const std::uint32_t first = static_cast<std::uint32_t>(m.vertices.size());
    for (int i = 0; i <= slices; ++i) {
        const double a = kTau * i / slices;
        add_vertex(m, {radius * std::sin(a), y, radius * std::cos(a)}, n);
    }
    for (int i = 0; i < slices; ++i) {
        const std::uint32_t p = first + i, q = first + i + 1;
        if (up) add_triangle(m, centre, p, q);
        else add_triangle(m, centre, q, p);
    }
}

}  // namespace

Mesh make_box(double hx, double hy, double hz) {
    Mesh m;
    // Each face: normal, and the two in-plane axes u, v with u x v = normal.
    const glm::dvec3 faces[6][3] = {
        {{1, 0, 0}, {0, 0, -1}, {0, 1, 0}}, {{-1, 0, 0}, {0, 0, 1}, {0, 1, 0}}, {{0, 1, 0}, {1, 0, 0}, {0, 0, -1}},
        {{0, -1, 0}, {1, 0, 0}, {0, 0, 1}}, {{0, 0, 1}, {1, 0, 0}, {0, 1, 0}},  {{0, 0, -1}, {-1, 0, 0}, {0, 1, 0}},
    };
    const glm::dvec3 h{hx, hy, hz};
    for (const auto& f : faces) {
        const glm::dvec3 n = f[0], u = f[1], v = f[2];
        const std::uint32_t a = add_vertex(m, (n - u - v) * h, n);
        const std::uint32_t b = add_vertex(m, (n + u - v) * h, n);
        const std::uint32_t c = add_vertex(m, (n + u + v) * h, n);
        const std::uint32_t d = add_vertex(m, (n - u + v) * h, n);
        add_quad(m, a, b, c, d);
    }
    return m;
}

Mesh make_sphere(double radius, int slices, int stacks) {
    Mesh m;
    for (int j = 0; j <= stacks; ++j) {
        const double theta = std::numbers::pi * j / stacks;  // from +y down
        for (int i = 0; i <= slices; ++i) {
            const double phi = kTau * i / slices;
            const glm::dvec3 n{std::sin(theta) * std::sin(phi), std::cos(theta), std::sin(theta) * std::cos(phi)};
            add_vertex(m, n * radius, n);
        }
    }
    const int row = slices + 1;
    for (int j = 0; j < stacks; ++j)
        for (int i = 0; i < slices; ++i) {
            const std::uint32_t a = j * row + i, b = (j + 1) * row + i;
            if (j != 0) add_triangle(m, a, b, a + 1);
            if (j != stacks - 1) add_triangle(m, a + 1, b, b + 1);
        }
    return m;
}

Mesh make_cylinder(double radius, double height, int slices) {
    Mesh m;
    const double h = height / 2;
    for (int i = 0; i <= slices; ++i) {
        const double a = kTau * i / slices;
        const glm::dvec3 n{std::sin(a), 0, std::cos(a)};
        add_vertex(m, {radius * n.x, -h, radius * n.z}, n);
        add_vertex(m, {radius * n.x, h, radius * n.z}, n);
    }
    for (int i = 0; i < slices; ++i) {
        const std::uint32_t b0 = 2 * i, t0 = 2 * i + 1, b1 = 2 * i + 2, t1 = 2 * i + 3;
        add_quad(m, b0, b1, t1, t0);
    }
    add_cap(m, radius, h, slices, true);
    add_cap(m, radius, -h, slices, false);
    return m;
}

Mesh make_cone(double radius, double height, int slices) {
    Mesh m;
    const double h = height / 2;
    // The side normal tilts up by the slope: (cos a, r/height, ...) normalised.
    const double ny = radius / height;
    for (int i = 0; i < slices; ++i) {
        const double a0 = kTau * i / slices, a1 = kTau * (i + 1) / slices, am = (a0 + a1) / 2;
        const std::uint32_t p =
            add_vertex(m, {radius * std::sin(a0), -h, radius * std::cos(a0)}, {std::sin(a0), ny, std::cos(a0)});
        const std::uint32_t q =
            add_vertex(m, {radius * std::sin(a1), -h, radius * std::cos(a1)}, {std::sin(a1), ny, std::cos(a1)});
        const std::uint32_t apex = add_vertex(m, {0, h, 0}, {std::sin(am), ny, std::cos(am)});
        add_triangle(m, p, q, apex);
    }
    add_cap(m, radius, -h, slices, false);
    return m;
}

Mesh make_torus(double major, double minor, int rings, int sides) {
    Mesh m;
    for (int i = 0; i <= rings; ++i) {
        const double u = kTau * i / rings;
        const glm::dvec3 dir{std::sin(u), 0, std::cos(u)};
        for (int j = 0; j <= sides; ++j) {
            const double v = kTau * j / sides;
            const glm::dvec3 n = dir * std::cos(v) + glm::dvec3(0, std::sin(v), 0);
            add_vertex(m, dir * major + n * minor, n);
        }
    }
    const int row = sides + 1;
    for (int i = 0; i < rings; ++i)
        for (int j = 0; j < sides; ++j) {
            const std::uint32_t a = i * row + j, b = (i + 1) * row + j;
            add_quad(m, a, b, b + 1, a + 1);
        }
    return m;
}

Mesh make_function_surface(const FunctionSurface& s) {
    Mesh m;
    const double dx = (s.x1 - s.x0) / s.nx, dy = (s.y1 - s.y0) / s.ny;
    const double hx = dx * 1e-3, hy = dy * 1e-3;
    for (int j = 0; j <= s.ny; ++j) {
        const double y = s.y0 + dy * j;
        for (int i = 0; i <= s.nx; ++i) {
            const double x = s.x0 + dx * i;
            const double z = s.f(x, y);
            glm::dvec2 g;
            if (s.gradient) g = s.gradient(x, y);
            else g = {(s.f(x + hx, y) - s.f(x - hx, y)) / (2 * hx), (s.f(x, y + hy) - s.f(x, y - hy)) / (2 * hy)};
            const std::uint32_t k = add_vertex(m, {x, y, z}, {-g.x, -g.y, 1.0});
            if (s.color) m.vertices[k].color = s.color(z);
        }
    }
    const int row = s.nx + 1;
    for (int j = 0; j < s.ny; ++j)
        for (int i = 0; i < s.nx; ++i) {
            const std::uint32_t a = j * row + i, b = a + 1, c = a + row + 1, d = a + row;
            add_quad(m, a, b, c, d);
        }
    return m;
}

}  // namespace vergence::runtime
