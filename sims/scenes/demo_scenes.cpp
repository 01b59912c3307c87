#include "sims/scenes/demo_scenes.h"

#include <array>

#include "runtime/animation/interpolators.h"

namespace vergence::sims {
namespace {

constexpr std::array<DemoInfo, 8> kDemos = {{
    {"helicopter",
     "the textbook's scene of elementary objects: a helicopter with spinning rotors "
     "hovering over a helipad among trees",
     &build_helicopter},
    {"landscape", "the function surface z = x sin(7x) cos(4y) under exponential-squared fog", &build_landscape},
    {"morph", "a sphere morphing into a cube and back (Morph weights driven by an Alpha)", &build_morph},
    {"skinned", "the textbook's arm: a skeleton of three bones bending a cylinder skin", &build_skinned},
    {"collision", "a sphere and a box moving toward each other, red while they touch (collision entry and exit)",
     &build_collision},
    {"sparkler", "the textbook's sparkler: a particle system throwing sparks that fall and fade (--particles N)",
     &build_sparkler},
    {"lod", "spheres under DistanceLOD nodes swinging near and far, a level per colour; axes with text labels",
     &build_lod},
    {"pick", "objects on a table to pick, rotate, translate, zoom and grab (--hand, or the mouse in a window)",
     &build_pick},
}};

}  // namespace

std::span<const DemoInfo> demo_scenes() { return kDemos; }

const DemoInfo* find_demo(std::string_view name) {
    for (const auto& d : kDemos)
        if (d.name == name) return &d;
    return nullptr;
}

}  // namespace vergence::sims
