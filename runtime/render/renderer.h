// Draws a scene for one eye into its framebuffer: Blinn-Phong lighting with directional and
// point lights, materials or per-vertex colour, and fog on the radial eye distance, all in
// world space. Shapes outside the eye's frustum are culled by their bounding spheres.
// Opaque shapes are drawn front to back; blended ones (alpha or additive materials:
// particles, text) after them, farthest first, depth-tested without writing depth. Unlit
// materials show their colour and texture as they are.
// Each combination of light counts, fog mode, specular and vertex colour gets its own
// compiled program: a software rasterizer pays for every branch and loop it cannot resolve
// at compile time. Needs a current OpenGL 3.3 core context for its whole life.
#pragma once

#include <cstdint>
#include <memory>
#include <span>
#include <unordered_map>
#include <utility>
#include <vector>

#include <glm/mat4x4.hpp>
#include <glm/vec3.hpp>

#include "base/result.h"
#include "runtime/render/gl_program.h"
#include "runtime/render/render_target.h"
#include "runtime/scene/scene.h"

namespace vergence::runtime {

struct EyeCamera {
    glm::dmat4 view_from_world{1.0};  // world (scene units) -> eye space (metres)
    glm::dmat4 projection{1.0};
    glm::dvec3 eye_world{0.0};  // the eye in world coordinates, for lighting and fog
};

struct DrawCounts {
    int drawn = 0, culled = 0;  // per eye: a shape both eyes see counts twice
    std::int64_t triangles = 0;  // in the shapes drawn, per eye
    int draw_calls = 0;  // glDrawElements calls: single-pass stereo makes one for both eyes
    std::int64_t upload_bytes = 0;  // vertex, index and sprite data sent to the GL for this pass
};

class Renderer {
public:
    static Result<std::unique_ptr<Renderer>> create();
    ~Renderer();

    // Compiles the programs the scene's shapes need (`stereo`: their single-pass variants), so
    // that the first frame does not wait for them. Optional: render() compiles what it lacks.
    Status prepare(const Scene& scene, std::span<const DrawItem> items, bool stereo = false);

    DrawCounts render(const Scene& scene, std::span<const DrawItem> items, const EyeCamera& eye,
                      const RenderTarget& target);
    // Both eyes in one pass into a layered target (RenderTarget::layered): each shape either eye
    // sees is drawn once, instanced twice, instance i with eye i's view-projection into layer i;
    // the same pixels as two render() calls into two targets. Shapes are sorted from the point
    // between the eyes, for both.
    DrawCounts render_stereo(const Scene& scene, std::span<const DrawItem> items, const EyeCamera (&eyes)[2],
                             const RenderTarget& layered);

private:
    struct GpuMesh {
        std::shared_ptr<const Mesh> mesh;  // kept alive while uploaded
        GLuint vao = 0, vbo = 0, ibo = 0, skin_vbo = 0;
        GLuint sprite_vbo = 0;  // instanced sprites: centre and size, colour, per sprite
        std::size_t sprite_capacity = 0;  // sprites the buffer holds
        GLsizei sprites = 0;  // sprites uploaded
        GLsizei index_count = 0;
        std::uint64_t revision = 0;  // of the vertices uploaded
    };
    struct GpuTexture {
        std::shared_ptr<const TextureImage> image;
        GLuint id = 0;
    };
    struct Uniforms {
        GLint model, normal_matrix, view_projection, eye, ambient_light;
        GLint directional_dir, directional_color;
        GLint point_position, point_color, point_attenuation;
        GLint ambient, diffuse, specular, emissive, shininess;
        GLint fog_color, fog_params;
        GLint joints, base_color, opacity;
        GLint sprite_right, sprite_up;
    };
    struct Program {
        GlProgram program;
        Uniforms u{};
        std::uint64_t frame_serial = 0;  // the eye pass whose uniforms it holds
    };
    Renderer() = default;
    const GpuMesh& upload(const std::shared_ptr<const Mesh>& mesh, std::int64_t& bytes);
    // A sprite mesh's sprites into its buffer: in place while they fit.
    void upload_sprites(GpuMesh& g, const Sprites& s, std::int64_t& bytes);
    GLuint texture(const std::shared_ptr<const TextureImage>& image);
    // The program for a variant key, compiled on first use.
    Result<Program*> program_for(std::uint32_t key);
    void set_frame_uniforms(Program& p, const Scene& scene, std::span<const EyeCamera> eyes);
    // One eye (render) or both (render_stereo) into the target.
    DrawCounts draw(const Scene& scene, std::span<const DrawItem> items, std::span<const EyeCamera> eyes,
                    const RenderTarget& target);

    std::unordered_map<std::uint32_t, std::unique_ptr<Program>> programs_;
    std::uint64_t serial_ = 0;
    std::unordered_map<const Mesh*, GpuMesh> meshes_;
    std::unordered_map<const TextureImage*, GpuTexture> textures_;
    struct Visible {
        double distance2;  // from the sort origin
        const DrawItem* item;
        int eyes;  // how many of the eyes see it
    };
    std::vector<Visible> visible_;  // reused each pass
};

}  // namespace vergence::runtime
