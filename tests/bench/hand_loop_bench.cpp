// Vergence's headless frame against a hand-written loop drawing the same picture
// (docs/PERFORMANCE.md, "Against a hand-written loop: the helicopter demo").
//
// The hand loop runs in this process, in its own EGL context: the helicopter scene built as
// the demo builds it, its graph walked once at setup for the shapes and their world matrices,
// then per frame and eye: bind the eye's RGBA16F target, clear, and per shape glUseProgram
// (when the variant changes), its uniforms, glBindVertexArray, glDrawElements; the anaglyph
// composed by runtime::Compositor into an RGBA8 target, glFinish, read_pixels. The same
// shader sources and variants (runtime/render/scene_shader.h), the same rig and head as
// `vergence demo helicopter --headless --tracker sim:still`. The scene stands still at its
// state of frame 0 (Vergence turns the rotors and lifts the helicopter); the head being fixed,
// the shapes inside each eye's frustum and their front-to-back order are found once, at setup,
// as the renderer finds them every frame.
//
// 1. The picture: the hand loop's frame 0 against Vergence's frame_00000.png, pixel by pixel.
// 2. Rounds, alternating: `vergence demo helicopter ... --no-frames` (stats.json frame_ms:
//    update, render, compose, glFinish, read-back, hash), the same with the scene held still
//    (`--rate 1000 --update-rate 1`: no fixed update in its 1000 first frames, every frame
//    the hand loop's picture) and the hand loop, at each size;
//    medians and p99 after the first frames of each run, and Vergence over the hand loop; and
//    the CPU time of every thread per frame (getrusage: Vergence's from a run of N frames less
//    a run of the warm-up frames alone).
// 3. The hand loop stage by stage, with a glFinish after each stage (eyes, compose), and the
//    frame hash Vergence computes (XXH3 of the read-back) timed on the hand loop's frame.
// 4. The compose pass taken apart: a copy of the compositor's anaglyph (checked to draw the
//    same), without its sRGB encoding, one texel, a constant colour.
//
//   hand_loop_bench [--frames 200] [--rounds 3] [--warmup 10] [--size WxH]...
//                   [--only hand|vergence] [--compare-only]
// --only runs one side's timed frames alone, nothing else (for perf); --size may be given
// several times (default 1280x720 and 320x180 per eye).
#include <malloc.h>
#include <sys/resource.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <functional>
#include <iterator>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <unordered_map>
#include <vector>

#include <glm/geometric.hpp>
#include <glm/gtc/type_ptr.hpp>
#include <glm/mat3x3.hpp>
#include <glm/mat4x4.hpp>
#include <nlohmann/json.hpp>

#include "base/clock.h"
#include "runtime/frame_stats.h"
#include "runtime/render/compositor.h"
#include "runtime/render/gl_context.h"
#include "runtime/render/gl_program.h"
#include "runtime/render/image.h"
#include "runtime/render/render_target.h"
#include "runtime/render/scene_shader.h"
#include "sims/scenes/demo_scenes.h"
#include "stereo/rig.h"
#include "tests/support/process.h"

using namespace vergence;

namespace {

constexpr double kScreenWidthM = 0.6, kScreenDistanceM = 0.65;  // application/options.h kDefaultScreen

// One frame of the hand loop: wall times of its stages, and the submission's CPU time on this
// thread (what Vergence's render_cpu_ms counts).
struct HandFrame {
    double frame_ms = 0, eyes_ms = 0, compose_ms = 0, finish_ms = 0, readback_ms = 0, submit_cpu_ms = 0;
};

class HandLoop {
public:
    // Builds the scene, uploads its meshes, compiles its variants, and finds each eye's draws.
    static std::unique_ptr<HandLoop> create(stereo::Extent eye_size);
    ~HandLoop();

    HandFrame frame();
    // Eyes, glFinish; compose, glFinish; read-back: each stage's wall time on its own.
    HandFrame staged_frame();
    // Both eyes drawn and finished, then `pass` (a draw into the composed frame's target)
    // timed to its glFinish; ms.
    double timed_pass(const std::function<void()>& pass);
    GLuint eye_texture(int i) const { return eyes_[i].target->texture(); }
    const runtime::RenderTarget& frame_target() const { return *frame_; }
    void compose();  // the eyes into the frame's target by runtime::Compositor
    void read_back() { runtime::read_pixels(frame_->framebuffer(), frame_->size(), image_, GL_COLOR_ATTACHMENT0); }
    const runtime::Image& image() const { return image_; }
    std::size_t draws_per_frame() const { return eyes_[0].draws.size() + eyes_[1].draws.size(); }
    std::int64_t triangles_per_frame() const;
    // glUseProgram calls between draws in a frame (both eyes), and the variants compiled.
    int program_switches_per_frame() const;
    std::size_t programs() const { return programs_.size(); }

private:
    struct Program {
        runtime::GlProgram program;
        GLint model = -1, normal_matrix = -1, view_projection = -1, eye = -1;
        GLint ambient = -1, diffuse = -1, specular = -1, emissive = -1, shininess = -1, opacity = -1;
    };
    struct Draw {
        const Program* program = nullptr;
        GLuint vao = 0;
        GLsizei index_count = 0;
        glm::mat4 model{1.0f};
        glm::mat3 normal{1.0f};
        const runtime::Material* material = nullptr;
    };
    struct Eye {
        glm::mat4 view_projection{1.0f};
        glm::vec3 eye_world{0.0f};
        std::vector<Draw> draws;  // front to back
        std::unique_ptr<runtime::RenderTarget> target;
    };
    struct Vao {
        GLuint vao = 0, vbo = 0, ibo = 0;
        GLsizei index_count = 0;
    };
    HandLoop() = default;
    Program& program_for(std::uint32_t variant);
    const Vao& vao_for(const runtime::Mesh& mesh);
    void draw_eye(const Eye& e) const;

    sims::DemoScene demo_;
    std::vector<runtime::DrawItem> items_;
    std::map<std::uint32_t, Program> programs_;
    std::unordered_map<const runtime::Mesh*, Vao> vaos_;
    std::array<Eye, 2> eyes_;
    std::unique_ptr<runtime::Compositor> compositor_;
    std::unique_ptr<runtime::RenderTarget> frame_;
    runtime::Image image_;
    glm::vec3 background_{0.0f};
};

// Frustum planes of a view-projection matrix, pointing inwards (Gribb and Hartmann, "Fast
// extraction of viewing frustum planes from the world-view-projection matrix", 2001), and the
// bounding-sphere test the renderer culls with (runtime/render/renderer.cpp).
bool outside_frustum(const glm::dmat4& m, const runtime::BoundingSphere& s) {
    auto row = [&](int r) { return glm::dvec4(m[0][r], m[1][r], m[2][r], m[3][r]); };
    const glm::dvec4 r0 = row(0), r1 = row(1), r2 = row(2), r3 = row(3);
    for (glm::dvec4 p : {r3 + r0, r3 - r0, r3 + r1, r3 - r1, r3 + r2, r3 - r2}) {
        p /= glm::length(glm::dvec3(p));
        if (glm::dot(glm::dvec3(p), s.centre) + p.w < -s.radius) return true;
    }
    return false;
}

double ms_since(Time t0, const SteadyClock& clock) { return to_millis(clock.now() - t0); }

HandLoop::Program& HandLoop::program_for(std::uint32_t variant) {
    auto it = programs_.find(variant);
    if (it != programs_.end()) return it->second;
    const std::string vs = runtime::scene_vertex_shader(variant), fs = runtime::scene_fragment_shader(variant);
    auto built = runtime::GlProgram::build("scene", vs.c_str(), fs.c_str());
    if (!built) {
        std::fprintf(stderr, "hand_loop_bench: %s\n", built.error().message.c_str());
        std::exit(1);
    }
    Program p;
    p.program = std::move(*built);
    const auto u = [&](const char* n) { return p.program.uniform(n); };
    p.model = u("u_model");
    p.normal_matrix = u("u_normal_matrix");
    p.view_projection = u("u_view_projection");
    p.eye = u("u_eye");
    p.ambient = u("u_ambient");
    p.diffuse = u("u_diffuse");
    p.specular = u("u_specular");
    p.emissive = u("u_emissive");
    p.shininess = u("u_shininess");
    p.opacity = u("u_opacity");
    // The lights and fog stand still: set once, as a hand-written program would.
    const runtime::Scene& scene = *demo_.scene;
    glUseProgram(p.program.id());
    glUniform3fv(u("u_ambient_light"), 1, glm::value_ptr(scene.ambient_light));
    std::vector<glm::vec3> dir, dcol, pp, pc, pa;
    for (const auto& l : scene.directional_lights) {
        dir.push_back(-glm::normalize(l.direction));  // towards the light
        dcol.push_back(l.color);
    }
    for (const auto& l : scene.point_lights) {
        pp.push_back(l.position);
        pc.push_back(l.color);
        pa.push_back(l.attenuation);
    }
    const auto n = [](const std::vector<glm::vec3>& v, int max) { return std::min<GLsizei>(max, GLsizei(v.size())); };
    if (!dir.empty()) {
        glUniform3fv(u("u_directional_dir"), n(dir, runtime::kMaxDirectionalLights), glm::value_ptr(dir[0]));
        glUniform3fv(u("u_directional_color"), n(dcol, runtime::kMaxDirectionalLights), glm::value_ptr(dcol[0]));
    }
    if (!pp.empty()) {
        glUniform3fv(u("u_point_position"), n(pp, runtime::kMaxPointLights), glm::value_ptr(pp[0]));
        glUniform3fv(u("u_point_color"), n(pc, runtime::kMaxPointLights), glm::value_ptr(pc[0]));
        glUniform3fv(u("u_point_attenuation"), n(pa, runtime::kMaxPointLights), glm::value_ptr(pa[0]));
    }
    glUniform3fv(u("u_fog_color"), 1, glm::value_ptr(scene.fog.color));
    glUniform3f(u("u_fog_params"), scene.fog.start, scene.fog.end, scene.fog.density);
    glUseProgram(0);
    return programs_.emplace(variant, std::move(p)).first->second;
}

// The renderer's vertex layout (runtime/render/renderer.cpp, upload): position, normal,
// colour, uv interleaved as runtime::Vertex.
const HandLoop::Vao& HandLoop::vao_for(const runtime::Mesh& mesh) {
    auto it = vaos_.find(&mesh);
    if (it != vaos_.end()) return it->second;
    Vao v;
    v.index_count = static_cast<GLsizei>(mesh.indices.size());
    glGenVertexArrays(1, &v.vao);
    glBindVertexArray(v.vao);
    glGenBuffers(1, &v.vbo);
    glBindBuffer(GL_ARRAY_BUFFER, v.vbo);
    glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(mesh.vertices.size() * sizeof(runtime::Vertex)),
                 mesh.vertices.data(), GL_STATIC_DRAW);
    glGenBuffers(1, &v.ibo);
    glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, v.ibo);
    glBufferData(GL_ELEMENT_ARRAY_BUFFER, static_cast<GLsizeiptr>(mesh.indices.size() * sizeof(std::uint32_t)),
                 mesh.indices.data(), GL_STATIC_DRAW);
    const auto stride = static_cast<GLsizei>(sizeof(runtime::Vertex));
    const auto at = [](std::size_t offset) { return reinterpret_cast<void*>(offset); };
    glEnableVertexAttribArray(0);
    glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, stride, at(offsetof(runtime::Vertex, position)));
    glEnableVertexAttribArray(1);
    glVertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, stride, at(offsetof(runtime::Vertex, normal)));
    glEnableVertexAttribArray(2);
    glVertexAttribPointer(2, 4, GL_FLOAT, GL_FALSE, stride, at(offsetof(runtime::Vertex, color)));
    glEnableVertexAttribArray(3);
    glVertexAttribPointer(3, 2, GL_FLOAT, GL_FALSE, stride, at(offsetof(runtime::Vertex, uv)));
    glBindVertexArray(0);
    return vaos_.emplace(&mesh, v).first->second;
}

std::unique_ptr<HandLoop> HandLoop::create(stereo::Extent eye_size) {
    std::unique_ptr<HandLoop> h(new HandLoop());
    h->demo_ = sims::build_helicopter();
    runtime::Scene& scene = *h->demo_.scene;
    h->background_ = scene.background;
    // The scene graph, once: frame 0 of the demo collects before any fixed update has run.
    scene.collect(h->items_);
    for (const runtime::DrawItem& item : h->items_) {
        const runtime::Material& m = item.shape->material();
        if (m.blend != runtime::Material::Blend::opaque || m.texture || m.two_sided ||
            runtime::scene_shader_skinned(*item.shape)) {
            std::fprintf(stderr, "hand_loop_bench: the hand loop draws opaque, one-sided, untextured shapes only\n");
            std::exit(1);
        }
    }

    // The demo's rig (application/run.cpp run_rig, viewer_rest): a 0.6 m screen with the eye
    // images' aspect, 63 mm IPD, convergence on the screen, clip 0.02 to 200 m, the head
    // resting 0.65 m before the screen's centre (sim:still).
    auto rig = stereo::StereoRig::for_screen(
        stereo::centred_screen(kScreenWidthM, kScreenWidthM * eye_size.height / eye_size.width));
    rig.set_ipd(stereo::kDefaultIpdM);
    rig.set_convergence(std::nullopt);
    rig.set_clip(0.02, 200.0);
    const stereo::EyeViews views = rig.eyes({0.0, 0.0, kScreenDistanceM}, glm::dquat(1, 0, 0, 0));
    const glm::dmat4 tracking_from_world = h->demo_.platform.tracking_from_world();
    const glm::dmat4 world_from_tracking = h->demo_.platform.world_from_tracking();

    const stereo::Eye* eyes[2] = {&views.left, &views.right};
    for (int e = 0; e < 2; ++e) {
        Eye& eye = h->eyes_[e];
        const glm::dmat4 view_projection = eyes[e]->projection * (eyes[e]->view * tracking_from_world);
        const glm::dvec3 eye_world = glm::dvec3(world_from_tracking * glm::dvec4(eyes[e]->position, 1.0));
        eye.view_projection = glm::mat4(view_projection);
        eye.eye_world = glm::vec3(eye_world);
        // What the renderer does every frame, done once: cull by bounding sphere, then opaque
        // shapes front to back by the squared distance to their spheres' centres (the same
        // keys in the same order give std::sort's same order).
        std::vector<std::pair<double, const runtime::DrawItem*>> visible;
        for (const runtime::DrawItem& item : h->items_) {
            if (outside_frustum(view_projection, item.bounds.sphere)) continue;
            const glm::dvec3 d = item.bounds.sphere.centre - eye_world;
            visible.push_back({glm::dot(d, d), &item});
        }
        std::sort(visible.begin(), visible.end(), [](const auto& a, const auto& b) {
            const bool ba = a.second->shape->material().blend != runtime::Material::Blend::opaque,
                       bb = b.second->shape->material().blend != runtime::Material::Blend::opaque;
            if (ba != bb) return bb;
            return ba ? a.first > b.first : a.first < b.first;
        });
        for (const auto& [_, item] : visible) {
            const Vao& v = h->vao_for(*item->shape->mesh());
            if (v.index_count == 0) continue;
            Draw d;
            d.program = &h->program_for(runtime::scene_shader_variant(scene, *item->shape));
            d.vao = v.vao;
            d.index_count = v.index_count;
            d.model = glm::mat4(item->world);
            d.normal = glm::mat3(glm::transpose(glm::inverse(glm::dmat3(item->world))));
            d.material = &item->shape->material();
            eye.draws.push_back(d);
        }
        eye.target =
            std::make_unique<runtime::RenderTarget>(eye_size, runtime::RenderTarget::Format::linear_with_depth);
    }
    auto c = runtime::Compositor::create();
    if (!c) {
        std::fprintf(stderr, "hand_loop_bench: %s\n", c.error().message.c_str());
        std::exit(1);
    }
    h->compositor_ = std::move(*c);
    h->frame_ = std::make_unique<runtime::RenderTarget>(stereo::composed_extent(stereo::OutputMode::anaglyph, eye_size),
                                                        runtime::RenderTarget::Format::rgba8);
    return h;
}

HandLoop::~HandLoop() {
    for (auto& [_, v] : vaos_) {
        glDeleteVertexArrays(1, &v.vao);
        glDeleteBuffers(1, &v.vbo);
        glDeleteBuffers(1, &v.ibo);
    }
}

std::int64_t HandLoop::triangles_per_frame() const {
    std::int64_t t = 0;
    for (const Eye& e : eyes_)
        for (const Draw& d : e.draws) t += d.index_count / 3;
    return t;
}

int HandLoop::program_switches_per_frame() const {
    int n = 0;
    for (const Eye& e : eyes_) {
        const Program* current = &std::prev(programs_.end())->second;  // the last one draw_eye binds
        for (const Draw& d : e.draws) {
            n += d.program != current;
            current = d.program;
        }
    }
    return n;
}

void HandLoop::draw_eye(const Eye& e) const {
    const stereo::Extent size = e.target->size();
    glBindFramebuffer(GL_FRAMEBUFFER, e.target->framebuffer());
    glViewport(0, 0, size.width, size.height);
    glEnable(GL_DEPTH_TEST);
    glDepthFunc(GL_LESS);
    glEnable(GL_CULL_FACE);  // every shape is one-sided
    glClearColor(background_.r, background_.g, background_.b, 1.0f);
    glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    const Program* current = nullptr;
    for (const auto& [_, program] : programs_) {
        glUseProgram(program.program.id());
        glUniformMatrix4fv(program.view_projection, 1, GL_FALSE, glm::value_ptr(e.view_projection));
        glUniform3fv(program.eye, 1, glm::value_ptr(e.eye_world));
        current = &program;
    }
    for (const Draw& d : e.draws) {
        if (d.program != current) {
            current = d.program;
            glUseProgram(current->program.id());
        }
        const runtime::Material& m = *d.material;
        glUniformMatrix4fv(current->model, 1, GL_FALSE, glm::value_ptr(d.model));
        glUniformMatrix3fv(current->normal_matrix, 1, GL_FALSE, glm::value_ptr(d.normal));
        glUniform3fv(current->ambient, 1, glm::value_ptr(m.ambient));
        glUniform3fv(current->diffuse, 1, glm::value_ptr(m.diffuse));
        glUniform3fv(current->specular, 1, glm::value_ptr(m.specular));
        glUniform3fv(current->emissive, 1, glm::value_ptr(m.emissive));
        glUniform1f(current->shininess, m.shininess);
        glUniform1f(current->opacity, m.opacity);
        glBindVertexArray(d.vao);
        glDrawElements(GL_TRIANGLES, d.index_count, GL_UNSIGNED_INT, nullptr);
    }
    glBindVertexArray(0);
}

void HandLoop::compose() {
    compositor_->compose(stereo::OutputMode::anaglyph, eyes_[0].target.get(), eyes_[1].target.get(),
                         frame_->framebuffer(), frame_->size());
}

HandFrame HandLoop::frame() {
    const SteadyClock clock;
    HandFrame f;
    const Time t0 = clock.now();
    const Duration cpu0 = thread_cpu_time();
    draw_eye(eyes_[0]);
    draw_eye(eyes_[1]);
    const Time t1 = clock.now();
    compose();
    f.submit_cpu_ms = to_millis(thread_cpu_time() - cpu0);
    const Time t2 = clock.now();
    glFinish();
    const Time t3 = clock.now();
    runtime::read_pixels(frame_->framebuffer(), frame_->size(), image_, GL_COLOR_ATTACHMENT0);
    const Time t4 = clock.now();
    f.eyes_ms = to_millis(t1 - t0);
    f.compose_ms = to_millis(t2 - t1);
    f.finish_ms = to_millis(t3 - t2);
    f.readback_ms = to_millis(t4 - t3);
    f.frame_ms = to_millis(t4 - t0);
    return f;
}

HandFrame HandLoop::staged_frame() {
    const SteadyClock clock;
    HandFrame f;
    const Time t0 = clock.now();
    draw_eye(eyes_[0]);
    draw_eye(eyes_[1]);
    glFinish();
    f.eyes_ms = ms_since(t0, clock);
    const Time t1 = clock.now();
    compose();
    glFinish();
    f.compose_ms = ms_since(t1, clock);
    const Time t2 = clock.now();
    runtime::read_pixels(frame_->framebuffer(), frame_->size(), image_, GL_COLOR_ATTACHMENT0);
    f.readback_ms = ms_since(t2, clock);
    f.frame_ms = ms_since(t0, clock);
    return f;
}

double HandLoop::timed_pass(const std::function<void()>& pass) {
    const SteadyClock clock;
    draw_eye(eyes_[0]);
    draw_eye(eyes_[1]);
    glFinish();
    const Time t0 = clock.now();
    pass();
    glFinish();
    return ms_since(t0, clock);
}

// The compose pass taken apart: the anaglyph layout of runtime/render/compositor.cpp copied
// (its output checked equal to the Compositor's), then without its sRGB encoding, one eye's
// texel alone, and a constant colour (the cost of a full-screen pass writing RGBA8).
class ComposeVariants {
public:
    static constexpr int kCount = 4;
    static constexpr const char* kNames[kCount] = {"copy of the compositor's anaglyph", "without the sRGB encoding",
                                                   "one eye's texel, no arithmetic", "a constant colour"};
    ComposeVariants();
    ~ComposeVariants() { glDeleteVertexArrays(1, &vao_); }
    void draw(int variant, GLuint left, GLuint right, const runtime::RenderTarget& out) const;

private:
    runtime::GlProgram programs_[kCount];
    GLuint vao_ = 0;
};

constexpr const char* kVariantVertexShader = R"(#version 330 core
void main() {
    vec2 p = vec2(float((gl_VertexID & 1) << 2) - 1.0, float((gl_VertexID & 2) << 1) - 1.0);
    gl_Position = vec4(p, 0.0, 1.0);
}
)";
constexpr const char* kVariantFragmentShader = R"(
uniform sampler2D u_left;
uniform sampler2D u_right;
uniform mat3 u_left_m;
uniform mat3 u_right_m;
out vec4 frag_color;
vec3 encode_srgb(vec3 c) {
    c = clamp(c, 0.0, 1.0);
    return mix(c * 12.92, 1.055 * pow(c, vec3(1.0 / 2.4)) - 0.055, step(vec3(0.0031308), c));
}
void main() {
    ivec2 px = ivec2(gl_FragCoord.xy);
#if VARIANT == 0
    vec3 c = u_left_m * texelFetch(u_left, px, 0).rgb + u_right_m * texelFetch(u_right, px, 0).rgb;
    frag_color = vec4(encode_srgb(c), 1.0);
#elif VARIANT == 1
    vec3 c = u_left_m * texelFetch(u_left, px, 0).rgb + u_right_m * texelFetch(u_right, px, 0).rgb;
    frag_color = vec4(clamp(c, 0.0, 1.0), 1.0);
#elif VARIANT == 2
    frag_color = vec4(texelFetch(u_left, px, 0).rgb, 1.0);
#else
    frag_color = vec4(0.5, 0.25, 0.125, 1.0);
#endif
}
)";

ComposeVariants::ComposeVariants() {
    for (int v = 0; v < kCount; ++v) {
        const std::string fs =
            "#version 330 core\n#define VARIANT " + std::to_string(v) + "\n" + kVariantFragmentShader;
        auto p = runtime::GlProgram::build("compose variant", kVariantVertexShader, fs.c_str());
        if (!p) {
            std::fprintf(stderr, "hand_loop_bench: %s\n", p.error().message.c_str());
            std::exit(1);
        }
        programs_[v] = std::move(*p);
        const GLuint id = programs_[v].id();
        glUseProgram(id);
        glUniform1i(glGetUniformLocation(id, "u_left"), 0);
        glUniform1i(glGetUniformLocation(id, "u_right"), 1);
        glUniformMatrix3fv(glGetUniformLocation(id, "u_left_m"), 1, GL_TRUE, stereo::kDuboisRedCyanLeft.data());
        glUniformMatrix3fv(glGetUniformLocation(id, "u_right_m"), 1, GL_TRUE, stereo::kDuboisRedCyanRight.data());
    }
    glUseProgram(0);
    glGenVertexArrays(1, &vao_);
}

// The same state as Compositor::compose sets.
void ComposeVariants::draw(int variant, GLuint left, GLuint right, const runtime::RenderTarget& out) const {
    glBindFramebuffer(GL_FRAMEBUFFER, out.framebuffer());
    glViewport(0, 0, out.size().width, out.size().height);
    glDisable(GL_DEPTH_TEST);
    glDisable(GL_CULL_FACE);
    glDisable(GL_FRAMEBUFFER_SRGB);
    glUseProgram(programs_[variant].id());
    glActiveTexture(GL_TEXTURE0);
    glBindTexture(GL_TEXTURE_2D, left);
    glActiveTexture(GL_TEXTURE1);
    glBindTexture(GL_TEXTURE_2D, right);
    glBindVertexArray(vao_);
    glDrawArrays(GL_TRIANGLES, 0, 3);
    glBindVertexArray(0);
    glActiveTexture(GL_TEXTURE0);
}

std::string size_name(stereo::Extent s) { return std::to_string(s.width) + "x" + std::to_string(s.height); }

// `vergence demo helicopter` headless, anaglyph, the head still; its stats.json. A still scene
// runs one fixed update a second of its virtual time and 1000 frames a second, so that no
// update comes in its first 1000 frames: the rotors and the helicopter stay as built, as the
// hand loop draws them.
nlohmann::json run_vergence(stereo::Extent size, int frames, bool write_frames, bool still, const std::string& dir) {
    std::vector<std::string> argv = {
        test::vergence_binary(), "demo",     "helicopter",           "--headless", "--stereo",  "anaglyph", "--size",
        size_name(size),         "--frames", std::to_string(frames), "--tracker",  "sim:still", "--out",    dir};
    if (!write_frames) argv.push_back("--no-frames");
    if (still) argv.insert(argv.end(), {"--rate", "1000", "--update-rate", "1"});
    const auto p = test::run_process(argv);
    if (p.exit_code != 0) {
        std::fprintf(stderr, "hand_loop_bench: vergence failed: %s\n", p.err.c_str());
        std::exit(1);
    }
    std::ifstream in(dir + "/stats.json");
    return nlohmann::json::parse(in);
}

// The hand loop's frame 0 against Vergence's: the largest channel difference and the pixels
// that differ at all.
void compare_pictures(HandLoop& hand, stereo::Extent size) {
    const std::string dir = test::scratch_dir("hand_loop_bench_picture_" + size_name(size));
    const auto stats = run_vergence(size, 1, true, false, dir);
    auto theirs = runtime::read_png(dir + "/frame_00000.png");
    if (!theirs) {
        std::fprintf(stderr, "hand_loop_bench: %s\n", theirs.error().message.c_str());
        std::exit(1);
    }
    hand.frame();
    const runtime::Image& ours = hand.image();
    if (ours.width != theirs->width || ours.height != theirs->height) {
        std::printf("%s: sizes differ (%dx%d against %dx%d)\n", size_name(size).c_str(), ours.width, ours.height,
                    theirs->width, theirs->height);
        return;
    }
    int largest = 0;
    std::size_t differ = 0;
    for (std::size_t i = 0; i < ours.rgba.size(); i += 4) {
        int d = 0;
        for (int c = 0; c < 4; ++c) d = std::max(d, std::abs(int(ours.rgba[i + c]) - int(theirs->rgba[i + c])));
        largest = std::max(largest, d);
        differ += d > 0;
    }
    const auto& f0 = stats["per_frame"][0];
    std::printf(
        "%s per eye: hand loop frame 0 against Vergence's frame_00000.png: largest channel difference %d, "
        "%zu of %zu pixels differ; hashes %s and %s; draws %zu and %d, triangles %lld and %lld; the hand loop's "
        "%zu programs, %d switches between draws a frame\n",
        size_name(size).c_str(), largest, differ, ours.rgba.size() / 4,
        runtime::hash_hex(runtime::image_hash(ours)).c_str(), f0["hash"].get<std::string>().c_str(),
        hand.draws_per_frame(), f0["drawn"].get<int>(), static_cast<long long>(hand.triangles_per_frame()),
        static_cast<long long>(f0["triangles"].get<std::int64_t>()), hand.programs(),
        hand.program_switches_per_frame());
}

struct VergenceSeries {
    std::vector<double> frame, cpu, gpu, output, interval;  // stats.json's, cpu with the update
    double all_threads_cpu_ms = 0;  // every thread's CPU time over the frames counted
    std::size_t counted = 0;
    std::vector<double> run_medians;  // each run's median frame, in the order run
};
struct HandSeries {
    std::vector<double> frame, cpu, eyes, compose, finish, readback;
    double all_threads_cpu_ms = 0;
    std::vector<double> run_medians;
};

std::string joined(const std::vector<double>& v) {
    std::string out;
    char buf[32];
    for (const double x : v) {
        std::snprintf(buf, sizeof buf, "%s%.2f", out.empty() ? "" : " ", x);
        out += buf;
    }
    return out;
}

double cpu_ms(const rusage& u) {
    return (u.ru_utime.tv_sec + u.ru_stime.tv_sec) * 1e3 + (u.ru_utime.tv_usec + u.ru_stime.tv_usec) * 1e-3;
}
// User and system time of every thread, this process's or its waited-for children's, ms.
double process_cpu_ms(int who) {
    rusage u{};
    getrusage(who, &u);
    return cpu_ms(u);
}

double median(const std::vector<double>& v) { return v.empty() ? 0.0 : runtime::percentiles(v).median; }
double p99(const std::vector<double>& v) { return v.empty() ? 0.0 : runtime::percentiles(v).p99; }

struct Options {
    int frames = 200, rounds = 3, warmup = 10;
    std::vector<stereo::Extent> sizes;
    std::string only;  // "", "hand" or "vergence"
    bool compare_only = false;
};

std::optional<Options> parse_options(int argc, char** argv) {
    Options o;
    for (int i = 1; i < argc; ++i) {
        const std::string k = argv[i];
        if (k == "--compare-only") {
            o.compare_only = true;
            continue;
        }
        if (i + 1 >= argc) {
            std::fprintf(stderr,
                         "usage: hand_loop_bench [--frames N] [--rounds R] [--warmup W] [--size WxH]... "
                         "[--only hand|vergence] [--compare-only]\n");
            return std::nullopt;
        }
        const std::string v = argv[++i];
        if (k == "--frames") o.frames = std::atoi(v.c_str());
        else if (k == "--rounds") o.rounds = std::atoi(v.c_str());
        else if (k == "--warmup") o.warmup = std::atoi(v.c_str());
        else if (k == "--only") o.only = v;
        else if (k == "--size") {
            stereo::Extent s;
            if (std::sscanf(v.c_str(), "%dx%d", &s.width, &s.height) != 2 || s.width <= 0 || s.height <= 0) {
                std::fprintf(stderr, "hand_loop_bench: --size %s: expected WxH, such as 1280x720\n", v.c_str());
                return std::nullopt;
            }
            o.sizes.push_back(s);
        } else {
            std::fprintf(stderr, "hand_loop_bench: unknown option %s (see the file's first lines)\n", k.c_str());
            return std::nullopt;
        }
    }
    if (!o.only.empty() && o.only != "hand" && o.only != "vergence") {
        std::fprintf(stderr, "hand_loop_bench: --only %s: expected hand or vergence\n", o.only.c_str());
        return std::nullopt;
    }
    if (o.warmup < 0 || o.warmup >= o.frames || o.frames > 1000 || o.rounds < 1) {
        std::fprintf(stderr,
                     "hand_loop_bench: --frames %d --warmup %d --rounds %d: need 0 <= W < N <= 1000 (the still "
                     "run's scene holds still for 1000 frames) and R >= 1\n",
                     o.frames, o.warmup, o.rounds);
        return std::nullopt;
    }
    if (o.sizes.empty()) o.sizes = {{1280, 720}, {320, 180}};
    return o;
}

// One run of `frames` and one of `warmup` frames: the difference of their CPU times (every
// thread's, the start-up cancelled) is the CPU time of the frames counted.
// A still run's frames must all be its first: no fixed step, one hash.
void add_vergence_run(stereo::Extent size, int frames, int warmup, bool still, VergenceSeries& v) {
    const std::string dir = test::scratch_dir("hand_loop_bench_" + size_name(size));
    const double c0 = process_cpu_ms(RUSAGE_CHILDREN);
    if (warmup > 0) run_vergence(size, warmup, false, still, dir);
    const double c1 = process_cpu_ms(RUSAGE_CHILDREN);
    const nlohmann::json stats = run_vergence(size, frames, false, still, dir);
    v.all_threads_cpu_ms += process_cpu_ms(RUSAGE_CHILDREN) - c1 - (c1 - c0);
    v.counted += static_cast<std::size_t>(frames - warmup);
    const auto& pf = stats["per_frame"];
    if (still)
        for (const auto& f : pf)
            if (f["fixed_steps"].get<int>() != 0 || f["hash"] != pf[0]["hash"]) {
                std::fprintf(stderr, "hand_loop_bench: the still run's frame %d moved\n", f["index"].get<int>());
                std::exit(1);
            }
    for (std::size_t i = static_cast<std::size_t>(warmup); i < pf.size(); ++i) {
        v.frame.push_back(pf[i]["frame_ms"].get<double>());
        v.cpu.push_back(pf[i]["update_ms"].get<double>() + pf[i]["render_cpu_ms"].get<double>());
        v.gpu.push_back(pf[i]["gpu_ms"].get<double>());
        v.output.push_back(pf[i]["output_ms"].get<double>());
        v.interval.push_back(pf[i]["interval_ms"].get<double>());
    }
    v.run_medians.push_back(median(std::vector<double>(v.frame.end() - (frames - warmup), v.frame.end())));
}

void add_hand_run(HandLoop& h, int frames, int warmup, HandSeries& v) {
    double c0 = 0;
    for (int i = 0; i < frames; ++i) {
        if (i == warmup) c0 = process_cpu_ms(RUSAGE_SELF);
        const HandFrame f = h.frame();
        if (i < warmup) continue;
        v.frame.push_back(f.frame_ms);
        v.cpu.push_back(f.submit_cpu_ms);
        v.eyes.push_back(f.eyes_ms);
        v.compose.push_back(f.compose_ms);
        v.finish.push_back(f.finish_ms);
        v.readback.push_back(f.readback_ms);
    }
    v.all_threads_cpu_ms += process_cpu_ms(RUSAGE_SELF) - c0;
    v.run_medians.push_back(median(std::vector<double>(v.frame.end() - (frames - warmup), v.frame.end())));
}

// Both sides in the columns of frame_bench: CPU is the thread's own time (Vergence: update
// and render CPU; the hand loop: its submission), "to glFinish" the rest of the wall time
// until glFinish returned, read-back what follows (Vergence's output_ms: with the hash). The
// CPU of every thread (the frame loop's, Mesa's GL thread, llvmpipe's rasterizer threads) per
// frame counted is what other load on the machine changes least.
void print_frames(const Options& o, std::map<std::string, VergenceSeries>& vergence,
                  std::map<std::string, VergenceSeries>& still, std::map<std::string, HandSeries>& hand) {
    std::printf(
        "\nhelicopter, anaglyph, sim:still, %d rounds x %d frames per side and size (first %d of each run left "
        "out)\n\n",
        o.rounds, o.frames, o.warmup);
    std::printf(
        "| per eye | side | frame median | frame p99 | CPU median | to glFinish median | read-back median | CPU of "
        "every thread per frame |\n");
    std::printf("|---|---|---|---|---|---|---|---|\n");
    for (const stereo::Extent s : o.sizes) {
        const std::string name = size_name(s);
        for (const auto& [side, series] : {std::pair{"Vergence", &vergence}, std::pair{"Vergence, still", &still}}) {
            if (o.only == "hand") break;
            const VergenceSeries& v = (*series)[name];
            std::printf("| %s | %s | %.2f ms | %.2f ms | %.3f ms | %.2f ms | %.2f ms | %.2f ms |\n", name.c_str(), side,
                        median(v.frame), p99(v.frame), median(v.cpu), median(v.gpu), median(v.output),
                        v.all_threads_cpu_ms / static_cast<double>(v.counted));
        }
        if (o.only != "vergence") {
            const HandSeries& v = hand[name];
            std::vector<double> to_finish(v.frame.size());
            for (std::size_t i = 0; i < v.frame.size(); ++i) to_finish[i] = v.frame[i] - v.readback[i] - v.cpu[i];
            std::printf("| %s | hand loop | %.2f ms | %.2f ms | %.3f ms | %.2f ms | %.2f ms | %.2f ms |\n",
                        name.c_str(), median(v.frame), p99(v.frame), median(v.cpu), median(to_finish),
                        median(v.readback), v.all_threads_cpu_ms / static_cast<double>(v.frame.size()));
        }
    }
    if (!o.only.empty()) return;
    std::printf("\n");
    for (const stereo::Extent s : o.sizes) {
        const std::string name = size_name(s);
        const HandSeries& h = hand[name];
        for (const auto& [side, series] : {std::pair{"Vergence", &vergence}, std::pair{"Vergence, still", &still}}) {
            const VergenceSeries& v = (*series)[name];
            std::printf(
                "%s per eye: %s / hand loop, median frame %.3f, p99 %.3f, CPU of every thread %.3f; its frame "
                "interval median %.2f ms\n",
                name.c_str(), side, median(v.frame) / median(h.frame), p99(v.frame) / p99(h.frame),
                (v.all_threads_cpu_ms / static_cast<double>(v.counted)) /
                    (h.all_threads_cpu_ms / static_cast<double>(h.frame.size())),
                median(v.interval));
        }
        std::printf("%s per eye, each run's median frame (ms): Vergence %s; still %s; hand loop %s\n", name.c_str(),
                    joined(vergence[name].run_medians).c_str(), joined(still[name].run_medians).c_str(),
                    joined(h.run_medians).c_str());
    }
}

// Each variant's pass after the eyes, timed to its glFinish, alternating with the Compositor's
// own pass, median of at most 60.
void print_compose_variants(const Options& o, std::map<std::string, std::unique_ptr<HandLoop>>& hands) {
    const ComposeVariants variants;
    std::printf("\nthe compose pass taken apart (median wall time of the pass and its glFinish)\n\n");
    std::printf("| per eye | runtime::Compositor |");
    for (const char* name : ComposeVariants::kNames) std::printf(" %s |", name);
    std::printf("\n|---|---|---|---|---|---|\n");
    for (const stereo::Extent s : o.sizes) {
        HandLoop& h = *hands[size_name(s)];
        const runtime::RenderTarget& out = h.frame_target();
        // The copy must draw what the Compositor draws.
        h.frame();
        const std::vector<std::uint8_t> composed = h.image().rgba;
        variants.draw(0, h.eye_texture(0), h.eye_texture(1), out);
        h.read_back();
        if (h.image().rgba != composed) {
            std::fprintf(stderr, "hand_loop_bench: the copy of the compositor's anaglyph draws another picture\n");
            std::exit(1);
        }
        std::vector<double> times[ComposeVariants::kCount + 1];
        for (int i = 0; i < std::min(o.frames, 60); ++i) {
            times[0].push_back(h.timed_pass([&] { h.compose(); }));
            for (int v = 0; v < ComposeVariants::kCount; ++v)
                times[v + 1].push_back(
                    h.timed_pass([&] { variants.draw(v, h.eye_texture(0), h.eye_texture(1), out); }));
        }
        std::printf("| %s |", size_name(s).c_str());
        for (const auto& t : times) std::printf(" %.2f ms |", median(t));
        std::printf("\n");
    }
}

// The hand loop's timed frames split at their calls, then frames with a glFinish after the
// eyes and after the compose pass (each stage's own cost), and XXH3 of the read-back frame
// (Vergence hashes every frame; the hand loop does not).
void print_stages(const Options& o, std::map<std::string, std::unique_ptr<HandLoop>>& hands,
                  std::map<std::string, HandSeries>& hand) {
    std::printf("\nhand loop, its timed frames by call (median wall time; llvmpipe rasterizes in glFinish)\n\n");
    std::printf("| per eye | eyes submitted | compose submitted | glFinish | read-back |\n|---|---|---|---|---|\n");
    for (const stereo::Extent s : o.sizes) {
        const HandSeries& v = hand[size_name(s)];
        std::printf("| %s | %.3f ms | %.3f ms | %.2f ms | %.2f ms |\n", size_name(s).c_str(), median(v.eyes),
                    median(v.compose), median(v.finish), median(v.readback));
    }
    std::printf("\nhand loop, %d frames with a glFinish after each stage (median wall time)\n\n", o.frames - o.warmup);
    std::printf(
        "| per eye | both eyes + glFinish | compose + glFinish | read-back | XXH3 of the frame "
        "|\n|---|---|---|---|---|\n");
    const SteadyClock clock;
    for (const stereo::Extent s : o.sizes) {
        HandLoop& h = *hands[size_name(s)];
        std::vector<double> eyes, compose, readback, hash;
        for (int i = 0; i < o.frames; ++i) {
            const HandFrame f = h.staged_frame();
            const Time t0 = clock.now();
            const std::uint64_t hash_value = runtime::image_hash(h.image());
            const double hash_ms = ms_since(t0, clock);
            if (hash_value == 0) std::printf("(a zero hash)\n");  // the hash is used, so it is computed
            if (i < o.warmup) continue;
            eyes.push_back(f.eyes_ms);
            compose.push_back(f.compose_ms);
            readback.push_back(f.readback_ms);
            hash.push_back(hash_ms);
        }
        std::printf("| %s | %.2f ms | %.2f ms | %.2f ms | %.3f ms |\n", size_name(s).c_str(), median(eyes),
                    median(compose), median(readback), median(hash));
    }
    print_compose_variants(o, hands);
}

}  // namespace

int main(int argc, char** argv) {
    const std::optional<Options> parsed = parse_options(argc, argv);
    if (!parsed) return 2;
    const Options& o = *parsed;

    // The process as the vergence executable sets itself up (application/run_main.cpp,
    // configure_process): frame-sized buffers reused from the heap, Mesa's GL thread on unless
    // the environment says otherwise. The subprocess inherits the same environment.
    mallopt(M_MMAP_THRESHOLD, 1 << 30);
    mallopt(M_TRIM_THRESHOLD, 1 << 30);
    if (!std::getenv("mesa_glthread")) {
        setenv("mesa_glthread", "true", 0);
        setenv("MESA_DEBUG", "silent", 0);
    }
    std::unique_ptr<runtime::GlContext> context;
    std::map<std::string, std::unique_ptr<HandLoop>> hands;
    if (o.only != "vergence") {
        auto c = runtime::create_headless_context();
        if (!c) {
            std::fprintf(stderr, "hand_loop_bench: %s\n", c.error().message.c_str());
            return 1;
        }
        context = std::move(*c);
        std::printf("%s, mesa_glthread=%s\n\n", context->description().c_str(), std::getenv("mesa_glthread"));
        for (const stereo::Extent s : o.sizes) {
            hands[size_name(s)] = HandLoop::create(s);
            if (o.only.empty()) compare_pictures(*hands[size_name(s)], s);
        }
        if (o.compare_only) return 0;
    }

    std::map<std::string, VergenceSeries> vergence, still;
    std::map<std::string, HandSeries> hand;
    // Odd rounds run the sides in the reverse order, so that neither comes always first after
    // the other size's runs.
    for (int r = 0; r < o.rounds; ++r)
        for (const stereo::Extent s : o.sizes) {
            const std::string name = size_name(s);
            for (int k = 0; k < 3; ++k) {
                const int side = r % 2 == 0 ? k : 2 - k;
                if (side == 0 && o.only != "hand") add_vergence_run(s, o.frames, o.warmup, false, vergence[name]);
                if (side == 1 && o.only != "hand") add_vergence_run(s, o.frames, o.warmup, true, still[name]);
                if (side == 2 && o.only != "vergence") add_hand_run(*hands[name], o.frames, o.warmup, hand[name]);
            }
        }
    print_frames(o, vergence, still, hand);
    if (o.only.empty()) print_stages(o, hands, hand);
    return 0;
}
