// A particle system in the scene: a fixed-update behaviour steps it, and once per frame its
// particles become quads facing the centre eye (the view plane's axes), coloured and faded
// by age, drawn unlit with additive or alpha blending: both eyes draw the same particles.
#pragma once

#include <memory>
#include <string>

#include "runtime/effects/particles.h"
#include "runtime/scene/scene.h"

namespace vergence::runtime {

struct ParticleLook {
    Material::Blend blend = Material::Blend::additive;
    bool round = true;  // a soft round dot (a Gaussian sprite) instead of a square
};

// Adds the system under `parent` (a shape named `name`, not pickable: layer mask 0) and its
// two behaviours to the scene; returns the system, owned by the scene.
ParticleSystem* add_particles(Scene& scene, Group& parent, const std::string& name, const EmitterParams& params,
                              std::uint64_t seed = 1, const ParticleLook& look = {});

// The quads for the particles as the viewer sees them, in the system's space (`right` and
// `up` unit axes there): four vertices and two triangles per particle.
void build_particle_quads(const ParticleSystem& system, const glm::dvec3& right, const glm::dvec3& up, Mesh& out);

}  // namespace vergence::runtime
