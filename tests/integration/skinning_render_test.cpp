// GPU skinning against CPU skinning: the Fox posed by the same joint matrices, drawn once
// skinned in the vertex shader and once from the CPU-skinned vertices, headless; the two
// images agree pixel for pixel within a small tolerance. And a texture sampled: the Fox's
// base colour image reaches the picture. The Fox has four influences at 6 of its 1,728
// vertices (three at 33), too few for a wrong fourth influence to show in a picture, so a
// sheet whose every inner vertex has four, coloured by where it lies at rest, is drawn
// both ways too: there a wrong influence moves the colours of most of the picture.
#include <gtest/gtest.h>

#include <glm/gtc/matrix_transform.hpp>

#include "runtime/gltf/gltf_scene.h"
#include "runtime/render/compositor.h"
#include "runtime/render/renderer.h"
#include "tests/integration/gl_fixture.h"
#include "tests/support/process.h"

namespace vergence::test {
namespace {

using namespace runtime;

class SkinningRender : public GlTest {
protected:
    Image render(Scene& scene, const Aabb& box) {
        auto renderer = Renderer::create();
        auto compositor = Compositor::create();
        EXPECT_TRUE(renderer && compositor);
        constexpr stereo::Extent kSize{240, 240};
        RenderTarget eye(kSize, RenderTarget::Format::linear_with_depth);
        RenderTarget out(kSize, RenderTarget::Format::rgba8);
        std::vector<DrawItem> items;
        scene.collect(items);
        // From the front and a little above, framing the box.
        const glm::dvec3 c = box.centre();
        const double r = glm::length(box.size());
        EyeCamera cam;
        cam.eye_world = c + glm::dvec3(r * 0.6, r * 0.3, r * 0.9);
        cam.view_from_world = glm::lookAt(cam.eye_world, c, glm::dvec3(0, 1, 0));
        cam.projection = glm::perspective(0.9, 1.0, r * 0.05, r * 4);
        renderer.value()->render(scene, items, cam, eye);
        compositor.value()->compose(stereo::OutputMode::left, &eye, nullptr, out.framebuffer(), kSize);
        return read_pixels(out.framebuffer(), kSize);
    }
};

TEST_F(SkinningRender, GpuAndCpuSkinningDrawTheSameFox) {
    auto model = GltfModel::load(source_dir() + "/tests/data/gltf/Fox.glb");
    ASSERT_TRUE(model) << model.error().message;
    auto shared = std::make_shared<const GltfModel>(std::move(*model));
    const auto clip = shared->find_animation("Run");
    ASSERT_TRUE(clip);
    Scene gpu_scene, cpu_scene;
    for (Scene* s : {&gpu_scene, &cpu_scene}) {
        s->background = {0, 0, 0};
        s->directional_lights = {{{-0.3f, -1.0f, -0.5f}, {1, 1, 1}}};
    }
    GltfSceneOptions o;
    o.clip = clip.value();
    GltfAnimator* gpu = GltfAnimator::add(gpu_scene, gpu_scene.root(), shared, o);
    o.gpu_skinning = false;
    GltfAnimator* cpu = GltfAnimator::add(cpu_scene, cpu_scene.root(), shared, o);
    ASSERT_TRUE(gpu->skinned().at(0).gpu);
    ASSERT_FALSE(cpu->skinned().at(0).gpu);
    gpu_scene.update(300 * kNanosPerMilli);
    cpu_scene.update(300 * kNanosPerMilli);
    const Image a = render(gpu_scene, gpu->bounds()), b = render(cpu_scene, cpu->bounds());
    ASSERT_EQ(a.rgba.size(), b.rgba.size());
    std::size_t covered = 0, off = 0;
    int worst = 0;
    for (std::size_t p = 0; p < a.rgba.size(); p += 4) {
        const bool lit = a.rgba[p] || a.rgba[p + 1] || a.rgba[p + 2];
        covered += lit;
        int d = 0;
        for (int c = 0; c < 3; ++c) d = std::max(d, std::abs(int(a.rgba[p + c]) - int(b.rgba[p + c])));
        worst = std::max(worst, d);
        off += d > 3;
    }
    std::printf("fox: %zu pixels covered, %zu differ by more than 3 of 255, worst %d\n", covered, off, worst);
    EXPECT_GT(covered, 4000u);  // the fox is in the picture
    // The two paths differ only in float rounding (the shader blends the matrices in another
    // order): a handful of silhouette pixels may flip.
    EXPECT_LE(off, covered / 200);
    // The texture reached the picture: the fox's fur is orange (red well above blue).
    std::size_t orange = 0;
    for (std::size_t p = 0; p < a.rgba.size(); p += 4) orange += a.rgba[p] > 60 && a.rgba[p] > a.rgba[p + 2] + 40;
    EXPECT_GT(orange, covered / 4);
}

// A sheet of 33 x 33 vertices over [-1, 1]^2 in z = 0, unlit, each vertex coloured by its
// rest position (u, v, 0.5) and bound to four joints by bilinear weights (plus 0.05 each,
// normalized: none is zero, none is equal to another inside), the joints turning and
// shifting it four different ways.
struct Sheet {
    std::shared_ptr<Mesh> mesh = std::make_shared<Mesh>();
    SkinData rest;
    std::vector<glm::mat4> joints{glm::mat4(1.0f),
                                  glm::translate(glm::mat4(1.0f), {0.25f, 0, 0}) *
                                      glm::rotate(glm::mat4(1.0f), glm::radians(15.0f), glm::vec3(0, 0, 1)),
                                  glm::translate(glm::mat4(1.0f), {0, 0.25f, 0}) *
                                      glm::rotate(glm::mat4(1.0f), glm::radians(-10.0f), glm::vec3(0, 0, 1)),
                                  glm::translate(glm::mat4(1.0f), {-0.1f, -0.2f, 0}) *
                                      glm::rotate(glm::mat4(1.0f), glm::radians(30.0f), glm::vec3(0, 0, 1))};

    Sheet() {
        constexpr int kN = 33;
        rest.joints.resize(1);
        rest.weights.resize(1);
        for (int j = 0; j < kN; ++j)
            for (int i = 0; i < kN; ++i) {
                const float u = static_cast<float>(i) / (kN - 1), v = static_cast<float>(j) / (kN - 1);
                Vertex vx;
                vx.position = {2 * u - 1, 2 * v - 1, 0};
                vx.color = {u, v, 0.5f, 1};
                mesh->vertices.push_back(vx);
                rest.positions.push_back(vx.position);
                rest.normals.push_back(vx.normal);
                glm::vec4 w((1 - u) * (1 - v), u * (1 - v), (1 - u) * v, u * v);
                w += 0.05f;
                w /= w.x + w.y + w.z + w.w;
                rest.joints[0].push_back({0, 1, 2, 3});
                rest.weights[0].push_back(w);
                if (i + 1 < kN && j + 1 < kN) {
                    const auto a = static_cast<std::uint32_t>(j * kN + i), b = a + 1, c = a + kN, d = c + 1;
                    mesh->indices.insert(mesh->indices.end(), {a, b, d, a, d, c});
                }
            }
    }
};

TEST_F(SkinningRender, GpuAndCpuSkinningAgreeWhereEveryVertexHasFourInfluences) {
    const Sheet sheet;
    SkinnedVertices cpu_vertices;
    skin(sheet.rest, sheet.joints, SkinningMethod::lbs, cpu_vertices);
    Aabb box;
    for (const glm::vec3& p : cpu_vertices.positions) box.add(glm::dvec3(p));
    Material m;
    m.unlit = true;
    m.vertex_color = true;
    m.two_sided = true;
    // The GPU's sheet: rest vertices, joints and weights, the joint matrices as a uniform.
    auto gpu_mesh = std::make_shared<Mesh>(*sheet.mesh);
    gpu_mesh->joints = sheet.rest.joints[0];
    gpu_mesh->weights = sheet.rest.weights[0];
    // The CPU's sheet: the skinned vertices.
    auto cpu_mesh = std::make_shared<Mesh>(*sheet.mesh);
    for (std::size_t v = 0; v < cpu_mesh->vertices.size(); ++v)
        cpu_mesh->vertices[v].position = cpu_vertices.positions[v];
    Scene gpu_scene, cpu_scene;
    Shape* gpu = gpu_scene.root().add(std::make_unique<Shape>("sheet", gpu_mesh, m));
    gpu->set_joints(std::make_shared<const std::vector<glm::mat4>>(sheet.joints));
    gpu->set_local_bounds(box, sphere_around(box));
    Shape* cpu = cpu_scene.root().add(std::make_unique<Shape>("sheet", cpu_mesh, m));
    cpu->set_local_bounds(box, sphere_around(box));
    for (Scene* s : {&gpu_scene, &cpu_scene}) s->background = {0, 0, 0};
    const Image a = render(gpu_scene, box), b = render(cpu_scene, box);
    ASSERT_EQ(a.rgba.size(), b.rgba.size());
    std::size_t covered = 0, off = 0;
    int worst = 0;
    for (std::size_t p = 0; p < a.rgba.size(); p += 4) {
        covered += a.rgba[p] || a.rgba[p + 1] || a.rgba[p + 2];
        int d = 0;
        for (int c = 0; c < 3; ++c) d = std::max(d, std::abs(int(a.rgba[p + c]) - int(b.rgba[p + c])));
        worst = std::max(worst, d);
        off += d > 3;
    }
    std::printf("sheet: %zu pixels covered, %zu differ by more than 3 of 255, worst %d\n", covered, off, worst);
    EXPECT_GT(covered, 10000u);  // most of the 240 x 240 picture
    // Float rounding alone moves a vertex by far less than a pixel; a wrong influence moves
    // inner vertices by 0.01 to 0.1 (2 to 20 pixels), which changes most covered pixels.
    EXPECT_LE(off, covered / 1000);
}

}  // namespace
}  // namespace vergence::test
