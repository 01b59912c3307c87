// The elementary shapes of the textbook's scenes (Java 3D's Box, Sphere, Cylinder, Cone, plus
// a torus) and the surface of a function z = f(x, y) on a grid. All have unit normals and
// counter-clockwise front faces; solids are centred at the origin, axes along y.
#pragma once

#include <functional>
#include <optional>

#include <glm/vec2.hpp>

#include "runtime/scene/mesh.h"

namespace vergence::runtime {

// A box with half-extents (hx, hy, hz), flat-shaded faces.
Mesh make_box(double hx, double hy, double hz);
// A UV sphere: `slices` around y, `stacks` from pole to pole.
Mesh make_sphere(double radius, int slices = 32, int stacks = 16);
// A capped cylinder of `height` along y.
Mesh make_cylinder(double radius, double height, int slices = 32);
// A capped cone of `height` along y, apex at +height/2.
Mesh make_cone(double radius, double height, int slices = 32);
// A torus around the y axis: `major` from the axis to the tube centre, `minor` tube radius.
Mesh make_torus(double major, double minor, int rings = 48, int sides = 24);

struct FunctionSurface {
    std::function<double(double, double)> f;  // z = f(x, y)
    // Optional exact gradient (df/dx, df/dy); central differences are used without it.
    std::function<glm::dvec2(double, double)> gradient;
    double x0 = -1, x1 = 1, y0 = -1, y1 = 1;
    int nx = 64, ny = 64;  // grid cells along x and y
    // Optional vertex colour as a function of z (linear RGBA).
    std::function<glm::vec4(double)> color;
};

// The surface (x, y, f(x, y)) with z up, front faces towards +z, normals
// normalize(-df/dx, -df/dy, 1).
Mesh make_function_surface(const FunctionSurface& s);

}  // namespace vergence::runtime
