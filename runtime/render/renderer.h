// Draws a scene for one eye into its framebuffer: Blinn-Phong lighting with directional and
// point lights, materials or per-vertex colour, and fog on the radial eye distance, all in
// world space. Shapes outside the eye's frustum are culled by their bounding spheres.
// Needs a current OpenGL 3.3 core context for its whole life.
#pragma once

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
    glm::dvec3 eye_world{0.0};        // the eye in world coordinates, for lighting and fog
};

struct DrawCounts {
    int drawn = 0, culled = 0;
    std::int64_t triangles = 0;  // in the shapes drawn
};

class Renderer {
public:
    static Result<std::unique_ptr<Renderer>> create();
    ~Renderer();

    DrawCounts render(const Scene& scene, std::span<const DrawItem> items, const EyeCamera& eye,
                      const RenderTarget& target);

private:
    struct GpuMesh {
        std::shared_ptr<const Mesh> mesh;  // kept alive while uploaded
        GLuint vao = 0, vbo = 0, ibo = 0;
        GLsizei index_count = 0;
    };
    struct Uniforms {
        GLint model, normal_matrix, view_projection, eye, ambient_light;
        GLint directional_count, directional_dir, directional_color;
        GLint point_count, point_position, point_color, point_attenuation;
        GLint ambient, diffuse, specular, emissive, shininess, vertex_color;
        GLint fog_mode, fog_color, fog_params;
    };
    explicit Renderer(GlProgram program);
    const GpuMesh& upload(const std::shared_ptr<const Mesh>& mesh);
    void set_frame_uniforms(const Scene& scene, const EyeCamera& eye);

    GlProgram program_;
    Uniforms u_{};
    std::unordered_map<const Mesh*, GpuMesh> meshes_;
    std::vector<std::pair<double, const DrawItem*>> visible_;  // reused each eye
};

}  // namespace vergence::runtime
