#include "runtime/render/renderer.h"

#include "runtime/render/scene_shader.h"

#include <algorithm>
#include <array>
#include <cstddef>
#include <stdexcept>
#include <string>

#include <glm/geometric.hpp>
#include <glm/gtc/type_ptr.hpp>
#include <glm/mat3x3.hpp>

namespace vergence::runtime {
namespace {

using Plane = glm::dvec4;

// Frustum planes of a view-projection matrix, pointing inwards (Gribb and Hartmann, "Fast
// extraction of viewing frustum planes from the world-view-projection matrix", 2001).
std::array<Plane, 6> frustum_planes(const glm::dmat4& m) {
    auto row = [&](int r) { return glm::dvec4(m[0][r], m[1][r], m[2][r], m[3][r]); };
    const glm::dvec4 r0 = row(0), r1 = row(1), r2 = row(2), r3 = row(3);
    std::array<Plane, 6> p = {r3 + r0, r3 - r0, r3 + r1, r3 - r1, r3 + r2, r3 - r2};
    for (auto& q : p) q /= glm::length(glm::dvec3(q));
    return p;
}

bool outside(const std::array<Plane, 6>& planes, const BoundingSphere& s) {
    for (const auto& p : planes)
        if (glm::dot(glm::dvec3(p), s.centre) + p.w < -s.radius) return true;
    return false;
}

}  // namespace

Result<std::unique_ptr<Renderer>> Renderer::create() {
    std::unique_ptr<Renderer> r(new Renderer());
    // Compile the richest variant now, so that a shader error shows at start-up.
    auto p = r->program_for(kRichestSceneShader);
    if (!p) return p.error();
    return r;
}

Status Renderer::prepare(const Scene& scene, std::span<const DrawItem> items, bool stereo) {
    for (const DrawItem& item : items)
        if (auto p = program_for(scene_shader_variant(scene, *item.shape) | (stereo ? kStereoBit : 0u)); !p)
            return p.error();
    return {};
}

Result<Renderer::Program*> Renderer::program_for(std::uint32_t key) {
    auto it = programs_.find(key);
    if (it != programs_.end()) return it->second.get();
    const std::string fs = scene_fragment_shader(key), vs = scene_vertex_shader(key);
    auto program = GlProgram::build("scene", vs.c_str(), fs.c_str());
    if (!program) return program.error();
    auto p = std::make_unique<Program>();
    p->program = std::move(*program);
    const auto u = [&](const char* n) { return p->program.uniform(n); };
    p->u = {u("u_model"),
            u("u_normal_matrix"),
            u("u_view_projection"),
            u("u_eye"),
            u("u_ambient_light"),
            u("u_directional_dir"),
            u("u_directional_color"),
            u("u_point_position"),
            u("u_point_color"),
            u("u_point_attenuation"),
            u("u_ambient"),
            u("u_diffuse"),
            u("u_specular"),
            u("u_emissive"),
            u("u_shininess"),
            u("u_fog_color"),
            u("u_fog_params"),
            u("u_joints"),
            u("u_base_color"),
            u("u_opacity"),
            u("u_sprite_right"),
            u("u_sprite_up")};
    return programs_.emplace(key, std::move(p)).first->second.get();
}

Renderer::~Renderer() {
    for (auto& [_, m] : meshes_) {
        glDeleteVertexArrays(1, &m.vao);
        glDeleteBuffers(1, &m.vbo);
        glDeleteBuffers(1, &m.ibo);
        glDeleteBuffers(1, &m.skin_vbo);
        glDeleteBuffers(1, &m.sprite_vbo);
    }
    for (auto& [_, t] : textures_) glDeleteTextures(1, &t.id);
}

GLuint Renderer::texture(const std::shared_ptr<const TextureImage>& image) {
    auto it = textures_.find(image.get());
    if (it != textures_.end()) return it->second.id;
    GpuTexture t;
    t.image = image;
    glGenTextures(1, &t.id);
    glBindTexture(GL_TEXTURE_2D, t.id);
    glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
    // glTF's uv (0, 0) is the image's top-left: the first row uploaded is v = 0.
    glTexImage2D(GL_TEXTURE_2D, 0, GL_SRGB8_ALPHA8, image->width, image->height, 0, GL_RGBA, GL_UNSIGNED_BYTE,
                 image->rgba.data());
    glGenerateMipmap(GL_TEXTURE_2D);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR_MIPMAP_LINEAR);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_REPEAT);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_REPEAT);
    return textures_.emplace(image.get(), std::move(t)).first->second.id;
}

void Renderer::upload_sprites(GpuMesh& g, const Sprites& s, std::int64_t& bytes) {
    const std::size_t n = std::min(s.centre_size.size(), s.color.size());
    constexpr std::size_t kStride = 2 * sizeof(glm::vec4);
    glBindBuffer(GL_ARRAY_BUFFER, g.sprite_vbo);
    if (n > g.sprite_capacity) {
        g.sprite_capacity = std::max(n, g.sprite_capacity * 3 / 2);
        glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(g.sprite_capacity * kStride), nullptr, GL_DYNAMIC_DRAW);
    }
    // Interleaved in place: centre and size, then colour, per sprite.
    if (n > 0) {
        auto* dst = static_cast<glm::vec4*>(glMapBufferRange(GL_ARRAY_BUFFER, 0, static_cast<GLsizeiptr>(n * kStride),
                                                             GL_MAP_WRITE_BIT | GL_MAP_INVALIDATE_RANGE_BIT));
        if (dst) {
            for (std::size_t i = 0; i < n; ++i) {
                dst[2 * i] = s.centre_size[i];
                dst[2 * i + 1] = s.color[i];
            }
            glUnmapBuffer(GL_ARRAY_BUFFER);
        }
    }
    g.sprites = static_cast<GLsizei>(n);
    bytes += static_cast<std::int64_t>(n * kStride);
}

const Renderer::GpuMesh& Renderer::upload(const std::shared_ptr<const Mesh>& mesh, std::int64_t& bytes) {
    auto it = meshes_.find(mesh.get());
    if (it != meshes_.end()) {
        GpuMesh& g = it->second;
        if (g.revision != mesh->revision && mesh->sprites) {
            upload_sprites(g, *mesh->sprites, bytes);  // the quad stays
            g.revision = mesh->revision;
        } else if (g.revision != mesh->revision) {
            bytes += static_cast<std::int64_t>(mesh->vertices.size() * sizeof(Vertex));
            // A deforming mesh: new vertices; a particle mesh: new triangles too.
            glBindBuffer(GL_ARRAY_BUFFER, g.vbo);
            glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(mesh->vertices.size() * sizeof(Vertex)),
                         mesh->vertices.data(), GL_DYNAMIC_DRAW);
            if (static_cast<std::size_t>(g.index_count) != mesh->indices.size()) {
                glBindVertexArray(g.vao);
                glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, g.ibo);
                glBufferData(GL_ELEMENT_ARRAY_BUFFER,
                             static_cast<GLsizeiptr>(mesh->indices.size() * sizeof(std::uint32_t)),
                             mesh->indices.data(), GL_DYNAMIC_DRAW);
                glBindVertexArray(0);
                g.index_count = static_cast<GLsizei>(mesh->indices.size());
                bytes += static_cast<std::int64_t>(mesh->indices.size() * sizeof(std::uint32_t));
            }
            g.revision = mesh->revision;
        }
        return g;
    }
    GpuMesh g;
    g.mesh = mesh;
    g.revision = mesh->revision;
    g.index_count = static_cast<GLsizei>(mesh->indices.size());
    glGenVertexArrays(1, &g.vao);
    glBindVertexArray(g.vao);
    glGenBuffers(1, &g.vbo);
    glBindBuffer(GL_ARRAY_BUFFER, g.vbo);
    glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(mesh->vertices.size() * sizeof(Vertex)),
                 mesh->vertices.data(), GL_STATIC_DRAW);
    glGenBuffers(1, &g.ibo);
    glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, g.ibo);
    glBufferData(GL_ELEMENT_ARRAY_BUFFER, static_cast<GLsizeiptr>(mesh->indices.size() * sizeof(std::uint32_t)),
                 mesh->indices.data(), GL_STATIC_DRAW);
    const auto stride = static_cast<GLsizei>(sizeof(Vertex));
    glEnableVertexAttribArray(0);
    glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, stride, reinterpret_cast<void*>(offsetof(Vertex, position)));
    glEnableVertexAttribArray(1);
    glVertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, stride, reinterpret_cast<void*>(offsetof(Vertex, normal)));
    glEnableVertexAttribArray(2);
    glVertexAttribPointer(2, 4, GL_FLOAT, GL_FALSE, stride, reinterpret_cast<void*>(offsetof(Vertex, color)));
    glEnableVertexAttribArray(3);
    glVertexAttribPointer(3, 2, GL_FLOAT, GL_FALSE, stride, reinterpret_cast<void*>(offsetof(Vertex, uv)));
    bytes += static_cast<std::int64_t>(mesh->vertices.size() * sizeof(Vertex) +
                                       mesh->indices.size() * sizeof(std::uint32_t));
    if (mesh->sprites) {
        // Per sprite (instance): centre and size at 6, colour at 7; the divisor is set per draw
        // (1, or 2 for both eyes in one pass).
        glGenBuffers(1, &g.sprite_vbo);
        upload_sprites(g, *mesh->sprites, bytes);
        const auto sprite_stride = static_cast<GLsizei>(2 * sizeof(glm::vec4));
        glEnableVertexAttribArray(6);
        glVertexAttribPointer(6, 4, GL_FLOAT, GL_FALSE, sprite_stride, nullptr);
        glEnableVertexAttribArray(7);
        glVertexAttribPointer(7, 4, GL_FLOAT, GL_FALSE, sprite_stride, reinterpret_cast<void*>(sizeof(glm::vec4)));
    }
    if (!mesh->joints.empty() && mesh->joints.size() == mesh->vertices.size() &&
        mesh->weights.size() == mesh->vertices.size()) {
        // Joints (four unsigned shorts) and weights (four floats) side by side per vertex.
        struct SkinAttr {
            glm::u16vec4 joints;
            glm::vec4 weights;
        };
        std::vector<SkinAttr> attrs(mesh->vertices.size());
        for (std::size_t i = 0; i < attrs.size(); ++i) attrs[i] = {mesh->joints[i], mesh->weights[i]};
        glGenBuffers(1, &g.skin_vbo);
        glBindBuffer(GL_ARRAY_BUFFER, g.skin_vbo);
        glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(attrs.size() * sizeof(SkinAttr)), attrs.data(),
                     GL_STATIC_DRAW);
        glEnableVertexAttribArray(4);
        glVertexAttribIPointer(4, 4, GL_UNSIGNED_SHORT, sizeof(SkinAttr),
                               reinterpret_cast<void*>(offsetof(SkinAttr, joints)));
        glEnableVertexAttribArray(5);
        glVertexAttribPointer(5, 4, GL_FLOAT, GL_FALSE, sizeof(SkinAttr),
                              reinterpret_cast<void*>(offsetof(SkinAttr, weights)));
    }
    glBindVertexArray(0);
    return meshes_.emplace(mesh.get(), std::move(g)).first->second;
}

void Renderer::set_frame_uniforms(Program& p, const Scene& scene, std::span<const EyeCamera> eyes) {
    const Uniforms& u = p.u;
    glm::mat4 vp[2];
    glm::vec3 eye[2];
    const auto n = static_cast<GLsizei>(std::min<std::size_t>(eyes.size(), 2));
    for (GLsizei i = 0; i < n; ++i) {
        vp[i] = glm::mat4(eyes[i].projection * eyes[i].view_from_world);
        eye[i] = glm::vec3(eyes[i].eye_world);
    }
    glUniformMatrix4fv(u.view_projection, n, GL_FALSE, glm::value_ptr(vp[0]));
    glUniform3fv(u.eye, n, glm::value_ptr(eye[0]));
    glUniform3fv(u.ambient_light, 1, glm::value_ptr(scene.ambient_light));

    std::array<glm::vec3, kMaxDirectionalLights> dir{}, dcol{};
    const int nd = std::min<int>(kMaxDirectionalLights, static_cast<int>(scene.directional_lights.size()));
    for (int i = 0; i < nd; ++i) {
        dir[i] = -glm::normalize(scene.directional_lights[i].direction);  // towards the light
        dcol[i] = scene.directional_lights[i].color;
    }
    if (nd) {
        glUniform3fv(u.directional_dir, nd, glm::value_ptr(dir[0]));
        glUniform3fv(u.directional_color, nd, glm::value_ptr(dcol[0]));
    }
    std::array<glm::vec3, kMaxPointLights> pp{}, pc{}, pa{};
    const int np = std::min<int>(kMaxPointLights, static_cast<int>(scene.point_lights.size()));
    for (int i = 0; i < np; ++i) {
        pp[i] = scene.point_lights[i].position;
        pc[i] = scene.point_lights[i].color;
        pa[i] = scene.point_lights[i].attenuation;
    }
    if (np) {
        glUniform3fv(u.point_position, np, glm::value_ptr(pp[0]));
        glUniform3fv(u.point_color, np, glm::value_ptr(pc[0]));
        glUniform3fv(u.point_attenuation, np, glm::value_ptr(pa[0]));
    }
    glUniform3fv(u.fog_color, 1, glm::value_ptr(scene.fog.color));
    glUniform3f(u.fog_params, scene.fog.start, scene.fog.end, scene.fog.density);
    p.frame_serial = serial_;
}

DrawCounts Renderer::render(const Scene& scene, std::span<const DrawItem> items, const EyeCamera& eye,
                            const RenderTarget& target) {
    return draw(scene, items, std::span(&eye, 1), target);
}

DrawCounts Renderer::render_stereo(const Scene& scene, std::span<const DrawItem> items, const EyeCamera (&eyes)[2],
                                   const RenderTarget& layered) {
    return draw(scene, items, eyes, layered);
}

DrawCounts Renderer::draw(const Scene& scene, std::span<const DrawItem> items, std::span<const EyeCamera> eyes,
                          const RenderTarget& target) {
    const bool stereo = eyes.size() == 2;
    glBindFramebuffer(GL_FRAMEBUFFER, target.framebuffer());
    glViewport(0, 0, target.size().width, target.size().height);
    glEnable(GL_DEPTH_TEST);
    glDepthFunc(GL_LESS);
    glDisable(GL_BLEND);
    glClearColor(scene.background.r, scene.background.g, scene.background.b, 1.0f);
    glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);  // every layer of a layered target
    ++serial_;
    Program* current = nullptr;

    std::array<std::array<Plane, 6>, 2> planes;
    for (std::size_t e = 0; e < eyes.size(); ++e)
        planes[e] = frustum_planes(eyes[e].projection * eyes[e].view_from_world);
    // Sorted from the eye, or from the point between two.
    const glm::dvec3 origin = stereo ? (eyes[0].eye_world + eyes[1].eye_world) * 0.5 : eyes[0].eye_world;
    DrawCounts counts;
    // Opaque shapes front to back, so that llvmpipe's early depth test skips the shading of
    // hidden fragments; then blended shapes back to front (by their bounding spheres'
    // centres), depth-tested against the opaque ones but not writing depth. A shape one eye
    // of two sees is drawn for both (the other eye clips it away).
    visible_.clear();
    for (const DrawItem& item : items) {
        int seen = 0;
        for (std::size_t e = 0; e < eyes.size(); ++e) seen += outside(planes[e], item.bounds.sphere) ? 0 : 1;
        counts.culled += static_cast<int>(eyes.size()) - seen;
        if (seen == 0) continue;
        const glm::dvec3 d = item.bounds.sphere.centre - origin;
        visible_.push_back({glm::dot(d, d), &item, seen});
    }
    std::sort(visible_.begin(), visible_.end(), [](const Visible& a, const Visible& b) {
        const bool ba = a.item->shape->material().blend != Material::Blend::opaque,
                   bb = b.item->shape->material().blend != Material::Blend::opaque;
        if (ba != bb) return bb;
        return ba ? a.distance2 > b.distance2 : a.distance2 < b.distance2;
    });

    bool culling_faces = false;
    Material::Blend blending = Material::Blend::opaque;
    glDisable(GL_CULL_FACE);
    for (const Visible& v : visible_) {
        const DrawItem* item = v.item;
        const GpuMesh& g = upload(item->shape->mesh(), counts.upload_bytes);
        const Material& m = item->shape->material();
        if (m.blend != blending) {
            blending = m.blend;
            glEnable(GL_BLEND);
            glDepthMask(GL_FALSE);
            glBlendFunc(GL_SRC_ALPHA, blending == Material::Blend::additive ? GL_ONE : GL_ONE_MINUS_SRC_ALPHA);
        }
        const Sprites* sprites = item->shape->mesh()->sprites ? &*item->shape->mesh()->sprites : nullptr;
        if (g.index_count == 0 || (sprites && g.sprites == 0)) continue;  // nothing to draw
        if (m.two_sided == culling_faces) {
            culling_faces = !m.two_sided;
            if (culling_faces) glEnable(GL_CULL_FACE);
            else glDisable(GL_CULL_FACE);
        }
        auto program = program_for(scene_shader_variant(scene, *item->shape) | (stereo ? kStereoBit : 0u));
        if (!program) throw std::runtime_error(program.error().message);  // a bug in our source
        if (*program != current) {
            current = *program;
            glUseProgram(current->program.id());
            if (current->frame_serial != serial_) set_frame_uniforms(*current, scene, eyes);
        }
        const Uniforms& u = current->u;
        const glm::mat4 model(item->world);
        const glm::mat3 normal(glm::transpose(glm::inverse(glm::dmat3(item->world))));
        glUniformMatrix4fv(u.model, 1, GL_FALSE, glm::value_ptr(model));
        glUniformMatrix3fv(u.normal_matrix, 1, GL_FALSE, glm::value_ptr(normal));
        glUniform3fv(u.ambient, 1, glm::value_ptr(m.ambient));
        glUniform3fv(u.diffuse, 1, glm::value_ptr(m.diffuse));
        glUniform3fv(u.specular, 1, glm::value_ptr(m.specular));
        glUniform3fv(u.emissive, 1, glm::value_ptr(m.emissive));
        glUniform1f(u.shininess, m.shininess);
        glUniform1f(u.opacity, m.opacity);
        if (scene_shader_skinned(*item->shape)) {
            const auto& joints = *item->shape->joints();
            glUniformMatrix4fv(u.joints, static_cast<GLsizei>(joints.size()), GL_FALSE, glm::value_ptr(joints[0]));
        }
        if (m.texture) {
            glActiveTexture(GL_TEXTURE0);
            glBindTexture(GL_TEXTURE_2D, texture(m.texture));
            glUniform1i(u.base_color, 0);
        }
        glBindVertexArray(g.vao);
        if (sprites) {
            // Every sprite an instance (each read by both eyes' instances in one pass).
            glUniform3fv(u.sprite_right, 1, glm::value_ptr(sprites->right));
            glUniform3fv(u.sprite_up, 1, glm::value_ptr(sprites->up));
            glVertexAttribDivisor(6, stereo ? 2 : 1);
            glVertexAttribDivisor(7, stereo ? 2 : 1);
            glDrawElementsInstanced(GL_TRIANGLES, g.index_count, GL_UNSIGNED_INT, nullptr,
                                    g.sprites * (stereo ? 2 : 1));
        } else if (stereo) {
            glDrawElementsInstanced(GL_TRIANGLES, g.index_count, GL_UNSIGNED_INT, nullptr, 2);
        } else {
            glDrawElements(GL_TRIANGLES, g.index_count, GL_UNSIGNED_INT, nullptr);
        }
        ++counts.draw_calls;
        counts.drawn += v.eyes;
        counts.triangles += static_cast<std::int64_t>(g.index_count / 3) * (sprites ? g.sprites : 1) * v.eyes;
    }
    glBindVertexArray(0);
    glDisable(GL_BLEND);
    glDepthMask(GL_TRUE);
    return counts;
}

}  // namespace vergence::runtime
