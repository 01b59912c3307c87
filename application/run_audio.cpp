#include "application/run_audio.h"

#include <cmath>

#include "runtime/scene/node.h"

namespace vergence::application {

Result<std::unique_ptr<RunAudio>> RunAudio::create(const std::string& path, const runtime::Scene& scene,
                                                   double display_rate_hz) {
    auto a = runtime::AudioRenderer::create_loopback();
    if (!a) return a.error();
    auto wav = runtime::WavWriter::create(path, (*a)->rate());
    if (!wav) return Error{"--audio: " + wav.error().message};
    for (const runtime::SceneSound& s : scene.sounds) (*a)->add(s.sound);
    return std::unique_ptr<RunAudio>(new RunAudio(std::move(*a), std::move(*wav), display_rate_hz));
}

Status RunAudio::mix(std::int64_t index, const runtime::Scene& scene) {
    for (std::size_t i = 0; i < scene.sounds.size(); ++i) {
        const runtime::SceneSound& s = scene.sounds[i];
        const glm::dmat4 m = s.at ? runtime::world_matrix(*s.at) : glm::dmat4(1.0);
        audio_->sound(i).position = glm::dvec3(m * glm::dvec4(s.sound.position, 1.0));
    }
    const auto until =
        static_cast<std::uint64_t>(std::llround(static_cast<double>(index + 1) * audio_->rate() / display_rate_hz_));
    if (until <= mixed_) return {};
    samples_.clear();
    audio_->render(static_cast<std::size_t>(until - mixed_), samples_);
    mixed_ = until;
    return wav_.append(samples_);
}

}  // namespace vergence::application
