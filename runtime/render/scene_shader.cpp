#include "runtime/render/scene_shader.h"

#include <algorithm>
#include <string>

namespace vergence::runtime {
namespace {

// Compiled with SKINNED and TEXTURED defined in front. A skinned vertex is moved by the
// blend of its four joints' matrices (linear blend skinning, the same matrices the CPU path
// uses), then by the shape's model matrix.
constexpr const char* kVertexShader = R"(
layout(location = 0) in vec3 a_position;
layout(location = 1) in vec3 a_normal;
layout(location = 2) in vec4 a_color;
layout(location = 3) in vec2 a_uv;
#if SKINNED
layout(location = 4) in uvec4 a_joints;
layout(location = 5) in vec4 a_weights;
uniform mat4 u_joints[64];
#endif
#if SPRITES
layout(location = 6) in vec4 a_centre_size;
layout(location = 7) in vec4 a_sprite_color;
uniform vec3 u_sprite_right;
uniform vec3 u_sprite_up;
#endif
uniform mat4 u_model;
uniform mat3 u_normal_matrix;
#if STEREO
uniform mat4 u_view_projection[2];
uniform vec3 u_eye[2];
flat out vec3 v_eye;
#else
uniform mat4 u_view_projection;
#endif
out vec3 v_world;
out vec3 v_normal;
out vec4 v_color;
out vec2 v_uv;
void main() {
#if SKINNED
    mat4 skin = a_weights.x * u_joints[a_joints.x] + a_weights.y * u_joints[a_joints.y] +
                a_weights.z * u_joints[a_joints.z] + a_weights.w * u_joints[a_joints.w];
    vec4 w = u_model * (skin * vec4(a_position, 1.0));
    v_normal = u_normal_matrix * (mat3(skin) * a_normal);
#elif SPRITES
    // The sprite's corner: its centre, along the view plane's axes by half its size.
    vec3 corner = a_centre_size.xyz + (u_sprite_right * a_position.x + u_sprite_up * a_position.y) *
                  (a_centre_size.w * 0.5);
    vec4 w = u_model * vec4(corner, 1.0);
    v_normal = u_normal_matrix * a_normal;
#else
    vec4 w = u_model * vec4(a_position, 1.0);
    v_normal = u_normal_matrix * a_normal;
#endif
    v_world = w.xyz;
#if SPRITES
    v_color = a_sprite_color;
#else
    v_color = a_color;
#endif
    v_uv = a_uv;
#if STEREO
    // Single-pass stereo: an even instance is the left eye's, an odd one the right's, drawn into
    // that eye's layer (sprites come in pairs, each sprite's attributes read by both).
    int eye = gl_InstanceID & 1;
    gl_Position = u_view_projection[eye] * w;
    v_eye = u_eye[eye];
    gl_Layer = eye;
#else
    gl_Position = u_view_projection * w;
#endif
}
)";

// Compiled with N_DIR, N_POINT, FOG (0 none, 1 linear, 2 exp, 3 exp2), SPECULAR and
// VERTEX_COLOR defined in front.
constexpr const char* kFragmentShader = R"(
in vec3 v_world;
in vec3 v_normal;
in vec4 v_color;
in vec2 v_uv;
#if TEXTURED
uniform sampler2D u_base_color;
#endif
#if STEREO
flat in vec3 v_eye;  // this instance's eye
#define EYE v_eye
#else
uniform vec3 u_eye;
#define EYE u_eye
#endif
uniform vec3 u_ambient_light;
uniform vec3 u_directional_dir[4];
uniform vec3 u_directional_color[4];
uniform vec3 u_point_position[4];
uniform vec3 u_point_color[4];
uniform vec3 u_point_attenuation[4];
uniform vec3 u_ambient;
uniform vec3 u_diffuse;
uniform vec3 u_specular;
uniform vec3 u_emissive;
uniform float u_shininess;
uniform float u_opacity;
uniform vec3 u_fog_color;
uniform vec3 u_fog_params;  // start, end, density
out vec4 frag_color;

vec3 blinn_phong(vec3 n, vec3 l, vec3 v, vec3 kd, vec3 light) {
    float nl = max(dot(n, l), 0.0);
    vec3 c = kd * nl;
#if SPECULAR
    float s = nl > 0.0 ? pow(max(dot(n, normalize(l + v)), 0.0), u_shininess) : 0.0;
    c += u_specular * s;
#endif
    return light * c;
}

void main() {
    vec3 n = normalize(v_normal);
    if (!gl_FrontFacing) n = -n;
    vec3 to_eye = EYE - v_world;
    float dist = length(to_eye);
    vec3 v = to_eye / max(dist, 1e-9);
#if VERTEX_COLOR
    vec3 kd = v_color.rgb;
    vec3 ka = v_color.rgb;
#else
    vec3 kd = u_diffuse;
    vec3 ka = u_ambient;
#endif
    float alpha = u_opacity;
#if VERTEX_COLOR
    alpha *= v_color.a;
#endif
#if TEXTURED
    vec4 texel = texture(u_base_color, v_uv);  // an sRGB texture: sampled as linear
    kd *= texel.rgb;
    ka *= texel.rgb;
    alpha *= texel.a;
#endif
#if UNLIT
    vec3 c = u_emissive + kd;
#else
    vec3 c = u_emissive + ka * u_ambient_light;
#if N_DIR > 0
    for (int i = 0; i < N_DIR; ++i)
        c += blinn_phong(n, u_directional_dir[i], v, kd, u_directional_color[i]);
#endif
#if N_POINT > 0
    for (int i = 0; i < N_POINT; ++i) {
        vec3 d = u_point_position[i] - v_world;
        float r = length(d);
        vec3 a = u_point_attenuation[i];
        float att = 1.0 / max(a.x + a.y * r + a.z * r * r, 1e-6);
        c += att * blinn_phong(n, d / max(r, 1e-9), v, kd, u_point_color[i]);
    }
#endif
#endif
#if FOG == 1
    c = mix(u_fog_color, c, clamp((u_fog_params.y - dist) / (u_fog_params.y - u_fog_params.x), 0.0, 1.0));
#elif FOG == 2
    c = mix(u_fog_color, c, clamp(exp(-u_fog_params.z * dist), 0.0, 1.0));
#elif FOG == 3
    c = mix(u_fog_color, c, clamp(exp(-(u_fog_params.z * dist) * (u_fog_params.z * dist)), 0.0, 1.0));
#endif
    frag_color = vec4(c, alpha);
}
)";

}  // namespace

std::uint32_t scene_shader_variant(const Scene& scene, const Shape& shape) {
    const Material& m = shape.material();
    const auto nd =
        static_cast<std::uint32_t>(std::min<std::size_t>(scene.directional_lights.size(), kMaxDirectionalLights));
    const auto np = static_cast<std::uint32_t>(std::min<std::size_t>(scene.point_lights.size(), kMaxPointLights));
    const bool specular = m.specular != glm::vec3(0.0f);
    return nd | np << 3 | static_cast<std::uint32_t>(scene.fog.mode) << 6 | (specular ? 1u : 0u) << 8 |
           (m.vertex_color ? 1u : 0u) << 9 | (scene_shader_skinned(shape) ? kSkinnedBit : 0u) |
           (m.texture ? kTexturedBit : 0u) | (m.unlit ? kUnlitBit : 0u) | (shape.mesh()->sprites ? kSpritesBit : 0u);
}

std::string scene_vertex_shader(std::uint32_t key) {
    const bool stereo = key & kStereoBit;
    return std::string("#version 330 core\n") +
           (stereo ? "#extension GL_ARB_shader_viewport_layer_array : enable\n"
                     "#extension GL_AMD_vertex_shader_layer : enable\n"
                   : "") +
           "#define SKINNED " + std::to_string(key >> 10 & 1) + "\n#define TEXTURED " + std::to_string(key >> 11 & 1) +
           "\n#define STEREO " + (stereo ? "1" : "0") + "\n#define SPRITES " + std::to_string(key >> 14 & 1) + "\n" +
           kVertexShader;
}

std::string scene_fragment_shader(std::uint32_t key) {
    return "#version 330 core\n#define N_DIR " + std::to_string(key & 7) + "\n#define N_POINT " +
           std::to_string(key >> 3 & 7) + "\n#define FOG " + std::to_string(key >> 6 & 3) + "\n#define SPECULAR " +
           std::to_string(key >> 8 & 1) + "\n#define VERTEX_COLOR " + std::to_string(key >> 9 & 1) +
           "\n#define TEXTURED " + std::to_string(key >> 11 & 1) + "\n#define UNLIT " + std::to_string(key >> 12 & 1) +
           "\n#define STEREO " + std::to_string(key >> 13 & 1) + "\n" + kFragmentShader;
}

bool scene_shader_skinned(const Shape& shape) {
    return shape.joints() && !shape.mesh()->joints.empty() && shape.joints()->size() <= kMaxGpuJoints;
}

}  // namespace vergence::runtime
