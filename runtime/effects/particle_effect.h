// A particle system in the scene: a fixed-update behaviour steps it, and once per frame its
// particles become sprites facing the centre eye (the view plane's axes), coloured and faded
// by age, drawn unlit with additive or alpha blending: both eyes draw the same particles. The
// sprites are instanced (Mesh::sprites: each particle's centre, size and colour, 32 bytes,
// in one buffer the renderer updates in place; the GPU makes the quads) or, for comparison,
// quads built on the CPU (4 vertices and 6 indices a particle, 216 bytes).
#pragma once

#include <memory>
#include <string>

#include "runtime/effects/particles.h"
#include "runtime/scene/scene.h"

namespace vergence::runtime {

struct ParticleLook {
    Material::Blend blend = Material::Blend::additive;
    bool round = true;  // a soft round dot (a Gaussian sprite) instead of a square
    bool instanced = true;  // false: quads built on the CPU each frame (build_particle_quads)
};

// Adds the system under `parent` (a shape named `name`, not pickable: layer mask 0) and its
// two behaviours to the scene; returns the system, owned by the scene.
ParticleSystem* add_particles(Scene& scene, Group& parent, const std::string& name, const EmitterParams& params,
                              std::uint64_t seed = 1, const ParticleLook& look = {});

// The quads for the particles as the viewer sees them, in the system's space (`right` and
// `up` unit axes there): four vertices and two triangles per particle.
void build_particle_quads(const ParticleSystem& system, const glm::dvec3& right, const glm::dvec3& up, Mesh& out);
// The same as instanced sprites: `out` gets the one quad (once) and each particle's centre,
// size and colour; its bounds are the quads' (each particle's extent along the axes).
void build_particle_sprites(const ParticleSystem& system, const glm::dvec3& right, const glm::dvec3& up, Mesh& out,
                            Aabb& bounds);

}  // namespace vergence::runtime
