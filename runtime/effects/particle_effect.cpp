#include "runtime/effects/particle_effect.h"

#include <algorithm>
#include <cmath>
#include <optional>

#include <glm/geometric.hpp>

namespace vergence::runtime {
namespace {

class ParticleStepper final : public Behavior {
public:
    explicit ParticleStepper(std::shared_ptr<ParticleSystem> s) : system_(std::move(s)) {}
    void update(Time t) override {
        if (last_ && t > *last_) system_->step(to_seconds(t - *last_));
        last_ = t;
    }

private:
    std::shared_ptr<ParticleSystem> system_;
    std::optional<Time> last_;
};

class ParticleQuads final : public ViewBehavior {
public:
    ParticleQuads(std::shared_ptr<ParticleSystem> s, Shape* shape, std::shared_ptr<Mesh> mesh, bool instanced)
        : system_(std::move(s)), shape_(shape), mesh_(std::move(mesh)), instanced_(instanced) {}
    void update_view(const Viewer& v) override {
        const glm::dmat4 inv = glm::inverse(world_matrix(*shape_));
        const glm::dvec3 right = glm::normalize(glm::dvec3(inv * glm::dvec4(v.right, 0.0)));
        const glm::dvec3 up = glm::normalize(glm::dvec3(inv * glm::dvec4(v.up, 0.0)));
        if (instanced_) {
            Aabb b;
            build_particle_sprites(*system_, right, up, *mesh_, b);
            ++mesh_->revision;
            // The sphere around the box: the quads' corners lie in it.
            const BoundingSphere sphere =
                b.empty() ? BoundingSphere{} : BoundingSphere{b.centre(), glm::length(b.max - b.min) / 2};
            shape_->set_local_bounds(b, sphere);
            return;
        }
        build_particle_quads(*system_, right, up, *mesh_);
        ++mesh_->revision;
        shape_->set_local_bounds(mesh_->bounds(), mesh_->bounding_sphere());
    }

private:
    std::shared_ptr<ParticleSystem> system_;
    Shape* shape_;
    std::shared_ptr<Mesh> mesh_;
    bool instanced_;
};

// A soft round dot: white, opacity a Gaussian of the distance from the centre.
std::shared_ptr<const TextureImage> dot_sprite() {
    static const auto image = [] {
        auto t = std::make_shared<TextureImage>();
        constexpr int kSize = 32;
        t->width = t->height = kSize;
        t->rgba.resize(kSize * kSize * 4);
        for (int y = 0; y < kSize; ++y)
            for (int x = 0; x < kSize; ++x) {
                const double dx = (x + 0.5) / kSize * 2 - 1, dy = (y + 0.5) / kSize * 2 - 1;
                const double a = std::exp(-(dx * dx + dy * dy) * 4.0) *
                                 std::clamp(1.0 - std::sqrt(dx * dx + dy * dy), 0.0, 1.0) * 1.6;
                std::uint8_t* p = &t->rgba[(y * kSize + x) * 4];
                p[0] = p[1] = p[2] = 255;
                p[3] = static_cast<std::uint8_t>(std::lround(std::clamp(a, 0.0, 1.0) * 255));
            }
        return std::shared_ptr<const TextureImage>(t);
    }();
    return image;
}

}  // namespace

void build_particle_quads(const ParticleSystem& system, const glm::dvec3& right, const glm::dvec3& up, Mesh& out) {
    const ParticleArrays& p = system.particles();
    const std::size_t n = p.x.size();
    out.vertices.resize(n * 4);
    out.indices.resize(n * 6);
    const glm::vec3 r(right), u(up), normal(glm::normalize(glm::cross(right, up)));
    static constexpr glm::vec2 kCorner[4] = {{-1, -1}, {1, -1}, {1, 1}, {-1, 1}};
    for (std::size_t i = 0; i < n; ++i) {
        const glm::vec3 c(p.x[i], p.y[i], p.z[i]);
        const float h = p.size[i] * 0.5f;
        const glm::vec4 colour = system.color(i);
        for (int k = 0; k < 4; ++k) {
            Vertex& v = out.vertices[i * 4 + k];
            v.position = c + (r * kCorner[k].x + u * kCorner[k].y) * h;
            v.normal = normal;
            v.color = colour;
            v.uv = (kCorner[k] + 1.0f) * 0.5f;
        }
        const auto b = static_cast<std::uint32_t>(i * 4);
        std::uint32_t* idx = &out.indices[i * 6];
        idx[0] = b, idx[1] = b + 1, idx[2] = b + 2, idx[3] = b, idx[4] = b + 2, idx[5] = b + 3;
    }
}

void build_particle_sprites(const ParticleSystem& system, const glm::dvec3& right, const glm::dvec3& up, Mesh& out,
                            Aabb& bounds) {
    const ParticleArrays& p = system.particles();
    const std::size_t n = p.x.size();
    const glm::vec3 r(right), u(up), normal(glm::normalize(glm::cross(right, up)));
    // The quad: its corners' x and y say how far along right and up; the same corners, uv and
    // triangles as build_particle_quads.
    static constexpr glm::vec2 kCorner[4] = {{-1, -1}, {1, -1}, {1, 1}, {-1, 1}};
    out.vertices.resize(4);
    for (int k = 0; k < 4; ++k) {
        Vertex& v = out.vertices[k];
        v.position = glm::vec3(kCorner[k], 0.0f);
        v.normal = normal;
        v.color = glm::vec4(1.0f);
        v.uv = (kCorner[k] + 1.0f) * 0.5f;
    }
    out.indices = {0, 1, 2, 0, 2, 3};
    Sprites& s = out.sprites ? *out.sprites : out.sprites.emplace();
    s.right = r;
    s.up = u;
    s.centre_size.resize(n);
    s.color.resize(n);
    // A quad's extent along each axis: its half size times |right| + |up| there.
    const glm::dvec3 reach = glm::abs(right) + glm::abs(up);
    bounds = Aabb{};
    for (std::size_t i = 0; i < n; ++i) {
        s.centre_size[i] = glm::vec4(p.x[i], p.y[i], p.z[i], p.size[i]);
        s.color[i] = system.color(i);
        const glm::dvec3 c(p.x[i], p.y[i], p.z[i]);
        const glm::dvec3 e = reach * (p.size[i] * 0.5);
        bounds.add(c - e);
        bounds.add(c + e);
    }
}

ParticleSystem* add_particles(Scene& scene, Group& parent, const std::string& name, const EmitterParams& params,
                              std::uint64_t seed, const ParticleLook& look) {
    auto system = std::make_shared<ParticleSystem>(params, seed);
    auto mesh = std::make_shared<Mesh>();
    Material m;
    m.unlit = true;
    m.vertex_color = true;
    m.two_sided = true;
    m.blend = look.blend;
    if (look.round) m.texture = dot_sprite();
    Shape* shape = parent.add(std::make_unique<Shape>(name, mesh, m));
    shape->set_layers(0);
    scene.add_behavior(std::make_unique<ParticleStepper>(system));
    scene.add_view_behavior(std::make_unique<ParticleQuads>(system, shape, mesh, look.instanced));
    return system.get();
}

}  // namespace vergence::runtime
