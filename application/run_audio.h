// --audio: the scene's sounds, heard from the centre eye, mixed in step with the frames
// (OpenAL Soft's loopback device) and streamed into a WAV file as they are mixed.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <glm/vec3.hpp>

#include "base/result.h"
#include "runtime/audio/spatial_sound.h"
#include "runtime/scene/scene.h"

namespace vergence::application {

class RunAudio {
public:
    // The mixer with the scene's sounds, and the WAV file at `path` (it appears when finished).
    static Result<std::unique_ptr<RunAudio>> create(const std::string& path, const runtime::Scene& scene,
                                                    double display_rate_hz);

    // The listener: the centre eye in world coordinates, looking along `forward`.
    void listen(const glm::dvec3& eye, const glm::dvec3& forward, const glm::dvec3& up) {
        audio_->set_listener(eye, forward, up);
    }
    // Frame `index`'s share: the sounds where their nodes are now, mixed up to the end of the
    // frame's slot (sample counts rounded on the whole run's timeline), appended to the file.
    Status mix(std::int64_t index, const runtime::Scene& scene);
    // The WAV file's header, then the file in place.
    Status finish() { return wav_.finish(); }
    std::uint64_t frames() const { return mixed_; }  // sample frames so far

private:
    RunAudio(std::unique_ptr<runtime::AudioRenderer> audio, runtime::WavWriter wav, double display_rate_hz)
        : audio_(std::move(audio)), wav_(std::move(wav)), display_rate_hz_(display_rate_hz) {}

    std::unique_ptr<runtime::AudioRenderer> audio_;
    runtime::WavWriter wav_;
    double display_rate_hz_;
    std::vector<float> samples_;  // this frame's, stereo, interleaved
    std::uint64_t mixed_ = 0;
};

}  // namespace vergence::application
