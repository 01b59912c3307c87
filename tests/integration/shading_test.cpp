// The renderer's lighting and fog against their equations, at the centre pixel of a square
// that faces the eye: Blinn-Phong with directional and point lights (Java 3D's attenuation),
// and linear, exp and exp2 fog on the radial distance (the OpenGL fog equations).
#include <gtest/gtest.h>

#include <cmath>

#include <glm/gtc/matrix_transform.hpp>

#include "runtime/render/compositor.h"
#include "runtime/render/renderer.h"
#include "runtime/scene/shapes.h"
#include "tests/integration/gl_fixture.h"

namespace vergence::test {
namespace {

using namespace runtime;

double srgb_byte(double linear) {
    const double c = std::clamp(linear, 0.0, 1.0);
    return 255.0 * (c <= 0.0031308 ? 12.92 * c : 1.055 * std::pow(c, 1 / 2.4) - 0.055);
}

class Shading : public GlTest {
protected:
    // Renders `scene` from the origin looking down -z and returns the centre pixel.
    glm::dvec3 centre_pixel(Scene& scene) {
        auto renderer = Renderer::create();
        auto compositor = Compositor::create();
        if (!renderer || !compositor) {
            ADD_FAILURE() << "renderer or compositor failed";
            return {};
        }
        constexpr stereo::Extent kSize{65, 65};
        RenderTarget eye(kSize, RenderTarget::Format::linear_with_depth);
        RenderTarget out(kSize, RenderTarget::Format::rgba8);
        std::vector<DrawItem> items;
        scene.collect(items);
        EyeCamera cam;
        cam.view_from_world = glm::dmat4(1.0);
        cam.projection = glm::perspective(0.5, 1.0, 0.1, 100.0);
        cam.eye_world = glm::dvec3(0.0);
        renderer.value()->render(scene, items, cam, eye);
        compositor.value()->compose(stereo::OutputMode::left, &eye, nullptr, out.framebuffer(), kSize);
        const Image img = read_pixels(out.framebuffer(), kSize);
        const std::uint8_t* p = img.pixel(32, 32);
        return {p[0], p[1], p[2]};
    }
    // A 2 m square at distance d, facing the eye (+z).
    static void add_square(Scene& s, double d, const Material& m) {
        s.root()
            .add(std::make_unique<Transform>("t", glm::translate(glm::dmat4(1), glm::dvec3(0, 0, -d))))
            ->add(std::make_unique<Shape>("square", std::make_shared<const Mesh>(make_box(1, 1, 0.001)), m));
    }
    static void expect_near(const glm::dvec3& got, const glm::dvec3& linear, const char* what) {
        for (int c = 0; c < 3; ++c) EXPECT_NEAR(got[c], srgb_byte(linear[c]), 1.0) << what << " channel " << c;
    }
};

TEST_F(Shading, DirectionalLightAndAmbient) {
    Scene s;
    s.ambient_light = glm::vec3(0.2f, 0.1f, 0.05f);
    s.directional_lights = {{{0, 0, -1}, {0.9f, 0.8f, 0.7f}}};  // travelling away from the eye
    Material m;
    m.ambient = {0.5f, 0.5f, 0.5f};
    m.diffuse = {0.4f, 0.3f, 0.2f};
    add_square(s, 5, m);
    // c = ka * A + kd * L * (n . l), with n . l = 1.
    expect_near(centre_pixel(s), {0.5 * 0.2 + 0.4 * 0.9, 0.5 * 0.1 + 0.3 * 0.8, 0.5 * 0.05 + 0.2 * 0.7}, "directional");
    // Light arriving at 60 degrees from the normal: n . l = cos 60 = 0.5.
    Scene s2;
    s2.directional_lights = {{{std::sin(1.0471975512), 0, -std::cos(1.0471975512)}, {1, 1, 1}}};
    s2.ambient_light = glm::vec3(0);
    add_square(s2, 5, m);
    expect_near(centre_pixel(s2), {0.4 * 0.5, 0.3 * 0.5, 0.2 * 0.5}, "oblique");
}

TEST_F(Shading, SpecularHighlightIsBlinnPhong) {
    Scene s;
    s.ambient_light = glm::vec3(0);
    // Light from behind the eye along the view axis: h = n, so the highlight is at its peak.
    s.directional_lights = {{{0, 0, -1}, {1, 1, 1}}};
    Material m;
    m.ambient = m.diffuse = glm::vec3(0.1f);
    m.specular = glm::vec3(0.5f);
    m.shininess = 20;
    add_square(s, 5, m);
    expect_near(centre_pixel(s), glm::dvec3(0.1 + 0.5), "specular peak");
}

TEST_F(Shading, PointLightAttenuates) {
    Scene s;
    s.ambient_light = glm::vec3(0);
    // 2 m in front of the square's centre: n . l = 1, attenuation 1 / (1 + 0.5 * 2 + 0.25 * 4).
    s.point_lights = {{{0, 0, -3}, {1, 1, 1}, {1, 0.5f, 0.25f}}};
    Material m;
    m.diffuse = {0.9f, 0.6f, 0.3f};
    add_square(s, 5, m);
    expect_near(centre_pixel(s), glm::dvec3(0.9, 0.6, 0.3) / 3.0, "point light");
}

TEST_F(Shading, FogOnTheEyeDistance) {
    Material glow;
    glow.ambient = glow.diffuse = glm::vec3(0);
    glow.emissive = {0.8f, 0.2f, 0.1f};
    const glm::dvec3 e{0.8, 0.2, 0.1}, fog{0.3, 0.4, 0.5};
    auto with_fog = [&](FogMode mode, double d) {
        Scene s;
        s.ambient_light = glm::vec3(0);
        s.fog.mode = mode;
        s.fog.color = glm::vec3(fog);
        s.fog.start = 2;
        s.fog.end = 12;
        s.fog.density = 0.1f;
        add_square(s, d, glow);
        return centre_pixel(s);
    };
    // Linear at d = 4.5: f = (12 - 4.5) / (12 - 2) = 0.75.
    expect_near(with_fog(FogMode::linear, 4.5), 0.75 * e + 0.25 * fog, "linear");
    // exp at d = 5: f = e^-0.5; exp2: f = e^-0.25.
    const double f1 = std::exp(-0.5), f2 = std::exp(-0.25);
    expect_near(with_fog(FogMode::exp, 5), f1 * e + (1 - f1) * fog, "exp");
    expect_near(with_fog(FogMode::exp2, 5), f2 * e + (1 - f2) * fog, "exp2");
    expect_near(with_fog(FogMode::none, 5), e, "none");
}

}  // namespace
}  // namespace vergence::test
