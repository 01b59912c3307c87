// The demo scenes' sounds, synthesized (deterministic, seamless loops at 48 kHz).
#pragma once

#include <memory>
#include <vector>

namespace vergence::sims {

inline constexpr int kSoundRate = 48000;
// A helicopter: an engine whine (110 and 220 Hz) and rotor noise, swelling at the blade
// pass rate (four passes every 1.5 s, as the demo's rotor turns); 1.5 s loop.
std::shared_ptr<const std::vector<float>> rotor_sound();
// A sparkler: short crackles (decaying noise bursts, about 60 a second); 1 s loop.
std::shared_ptr<const std::vector<float>> crackle_sound();

}  // namespace vergence::sims
