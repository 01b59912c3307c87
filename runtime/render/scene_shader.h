// The scene's shaders (runtime/render/renderer.h draws with them): Blinn-Phong with directional
// and point lights, materials or vertex colour, a texture, fog, skinning on the GPU; each
// combination of these is a variant of its own, compiled alone (a software rasterizer pays for
// every branch it cannot resolve at compile time). The uniforms are named u_model,
// u_normal_matrix, u_view_projection, u_eye, u_ambient_light, u_directional_dir/_color[4],
// u_point_position/_color/_attenuation[4], u_ambient, u_diffuse, u_specular, u_emissive,
// u_shininess, u_opacity, u_fog_color, u_fog_params (start, end, density), u_joints[64],
// u_base_color; the attributes are at locations 0 position, 1 normal, 2 colour, 3 uv,
// 4 joints, 5 weights.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

#include "runtime/scene/scene.h"

namespace vergence::runtime {

// A variant: 3 bits each for the light counts, 2 for the fog mode, 1 each for specular,
// vertex colour, skinning, a texture, unlit, and single-pass stereo (kStereoBit: u_view_projection
// and u_eye are arrays of two, one per eye; instance i draws eye i into layer i).
inline constexpr std::uint32_t kSkinnedBit = 1u << 10, kTexturedBit = 1u << 11, kUnlitBit = 1u << 12,
                               kStereoBit = 1u << 13,
                               // Instanced sprites (Mesh::sprites): each instance's centre and size at
    // location 6, colour at 7 (as a vertex colour); u_sprite_right, u_sprite_up.
    kSpritesBit = 1u << 14;
inline constexpr std::size_t kMaxGpuJoints = 64;
// The variant with everything, compiled at start-up so that a shader error shows at once.
inline constexpr std::uint32_t kRichestSceneShader =
    kMaxDirectionalLights | kMaxPointLights << 3 | 3u << 6 | 1u << 8 | 1u << 9 | kSkinnedBit | kTexturedBit;

// The variant a shape of this scene is drawn with.
std::uint32_t scene_shader_variant(const Scene& scene, const Shape& shape);
// Whether the shape is skinned on the GPU (its joints fit u_joints).
bool scene_shader_skinned(const Shape& shape);
// The variant's GLSL 3.30 sources.
std::string scene_vertex_shader(std::uint32_t variant);
std::string scene_fragment_shader(std::uint32_t variant);

}  // namespace vergence::runtime
