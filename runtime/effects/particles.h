// Particle systems after Reeves, "Particle Systems: A Technique for Modeling a Class of Fuzzy
// Objects" (SIGGRAPH 1983): an emitter gives birth to particles at a rate (mean plus variance),
// each with a position, velocity, colour, size, transparency and lifetime drawn from the
// emitter's ranges; forces (gravity, linear drag) move them; they die at the end of their
// life. Deterministic for a seed: the random numbers come from SplitMix64 (Steele, Lea and
// Flood 2014) in the documented order below, so a test can replay the emitter's equations.
//
// One step of dt seconds:
//   1. the system's clock advances by dt, and every living particle moves by the exact
//      solution of dv/dt = g - k v over dt (k the drag; no integration error, whatever the
//      step); a particle's age is the clock less its birth time;
//   2. those whose age reached their lifetime die (the last particle takes a dead one's slot);
//   3. births: n = floor(carry + (rate + R * rate_variance) * dt), the fraction carried to the
//      next step; each newborn takes, in this order: speed = speed + R * speed_variance, a
//      direction uniform in the cone of half-angle `spread` about `direction` (cos theta =
//      1 - (1 - cos spread) U, phi = 2 pi U), lifetime = lifetime + R * lifetime_variance,
//      size = size + R * size_variance; it starts at the emitter with age 0.
// R is Reeves' Rand() in [-1, 1): 2U - 1, U = (next >> 11) * 2^-53 in [0, 1). A newborn's
// direction is a x sin theta cos phi + b x sin theta sin phi + d cos theta with d the unit
// direction, a = normalize(cross(d, |d.y| < 0.9 ? y : x)), b = cross(d, a).
#pragma once

#include <cstdint>
#include <vector>

#include <glm/vec3.hpp>
#include <glm/vec4.hpp>

namespace vergence::runtime {

struct EmitterParams {
    glm::vec3 position{0.0f};  // a point emitter, in the system's space
    double rate = 100, rate_variance = 0;  // particles per second
    glm::vec3 direction{0, 1, 0};
    double spread = 3.14159265358979323846;  // cone half-angle, radians (pi: every direction)
    double speed = 1, speed_variance = 0;  // units per second
    double lifetime = 1, lifetime_variance = 0;  // seconds
    double size = 0.05, size_variance = 0;  // a particle's width, units
    glm::vec4 birth_color{1.0f};  // linear RGB and opacity, at birth
    glm::vec4 death_color{1.0f, 1.0f, 1.0f, 0.0f};  // at the end of life; linear in between
    glm::vec3 gravity{0, -9.81f, 0};  // units per second squared
    double drag = 0;  // k, per second: dv/dt = gravity - k v
    std::size_t max_particles = 1'000'000;  // births beyond this are dropped
};

// The living particles, structure of arrays (the update loop vectorizes over them).
struct ParticleArrays {
    std::vector<float> x, y, z, vx, vy, vz, life, size;
    std::vector<double> birth;  // the system's time at birth, seconds
    std::vector<std::uint64_t> id;  // birth order, from 0
};

class ParticleSystem {
public:
    explicit ParticleSystem(const EmitterParams& params, std::uint64_t seed = 1);

    void step(double dt);
    std::size_t count() const { return p_.x.size(); }
    std::uint64_t born() const { return born_; }
    const ParticleArrays& particles() const { return p_; }
    const EmitterParams& params() const { return params_; }
    EmitterParams& params() { return params_; }
    double time() const { return time_; }  // seconds of steps so far
    double age(std::size_t i) const { return time_ - p_.birth[i]; }
    // A particle's colour and opacity now: birth to death colour by age / lifetime.
    glm::vec4 color(std::size_t i) const;

    // Moves every particle by dt without births or deaths (the update the benchmark times).
    void advance(double dt);

private:
    double uniform();  // U in [0, 1)
    double reeves();  // R in [-1, 1)
    void emit(double dt);

    EmitterParams params_;
    std::uint64_t state_;
    double carry_ = 0;
    double time_ = 0;
    std::uint64_t born_ = 0;
    ParticleArrays p_;
};

}  // namespace vergence::runtime
