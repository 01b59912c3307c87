// GPU skinning against CPU skinning: the Fox posed by the same joint matrices, drawn once
// skinned in the vertex shader and once from the CPU-skinned vertices, headless; the two
// images agree pixel for pixel within a small tolerance. And a texture sampled: the Fox's
// base colour image reaches the picture.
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
    for (std::size_t p = 0; p < a.rgba.size(); p += 4)
        orange += a.rgba[p] > 60 && a.rgba[p] > a.rgba[p + 2] + 40;
    EXPECT_GT(orange, covered / 4);
}

}  // namespace
}  // namespace vergence::test
