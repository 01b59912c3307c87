#include "runtime/audio/spatial_sound.h"

#include <AL/al.h>
#include <AL/alc.h>
#include <AL/alext.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <fstream>

#include <glm/geometric.hpp>

namespace vergence::runtime {

double table_gain(const std::vector<glm::dvec2>& t, double d) {
    if (t.empty()) return 1.0;
    if (d <= t.front().x) return t.front().y;
    for (std::size_t i = 1; i < t.size(); ++i)
        if (d <= t[i].x) {
            const double span = t[i].x - t[i - 1].x;
            const double a = span > 0 ? (d - t[i - 1].x) / span : 1.0;
            return t[i - 1].y + a * (t[i].y - t[i - 1].y);
        }
    return t.back().y;
}

double openal_gain(DistanceModel m, double d, double ref, double rolloff, double max) {
    switch (m) {
        case DistanceModel::table:
        case DistanceModel::none: return 1.0;
        case DistanceModel::inverse_clamped: d = std::clamp(d, ref, max); [[fallthrough]];
        case DistanceModel::inverse: return std::clamp(ref / (ref + rolloff * (d - ref)), 0.0, 1.0);
        case DistanceModel::linear_clamped: d = std::clamp(d, ref, max); [[fallthrough]];
        case DistanceModel::linear: return std::clamp(1 - rolloff * (std::min(d, max) - ref) / (max - ref), 0.0, 1.0);
        case DistanceModel::exponent_clamped: d = std::clamp(d, ref, max); [[fallthrough]];
        case DistanceModel::exponent: return std::clamp(std::pow(d / ref, -rolloff), 0.0, 1.0);
    }
    return 1.0;
}

namespace {

// A sample in [-1, 1] (clipped) as 16-bit PCM.
std::int16_t pcm16(float s) { return static_cast<std::int16_t>(std::lround(std::clamp(s, -1.0f, 1.0f) * 32767.0f)); }

ALenum al_model(DistanceModel m) {
    switch (m) {
        case DistanceModel::table:
        case DistanceModel::none: return AL_NONE;
        case DistanceModel::inverse: return AL_INVERSE_DISTANCE;
        case DistanceModel::inverse_clamped: return AL_INVERSE_DISTANCE_CLAMPED;
        case DistanceModel::linear: return AL_LINEAR_DISTANCE;
        case DistanceModel::linear_clamped: return AL_LINEAR_DISTANCE_CLAMPED;
        case DistanceModel::exponent: return AL_EXPONENT_DISTANCE;
        case DistanceModel::exponent_clamped: return AL_EXPONENT_DISTANCE_CLAMPED;
    }
    return AL_NONE;
}

}  // namespace

struct AudioRenderer::Al {
    ALCdevice* device = nullptr;
    ALCcontext* context = nullptr;
    LPALCRENDERSAMPLESSOFT render = nullptr;
    ~Al() {
        if (context) {
            alcMakeContextCurrent(nullptr);
            alcDestroyContext(context);
        }
        if (device) alcCloseDevice(device);
    }
};

Result<std::unique_ptr<AudioRenderer>> AudioRenderer::create_loopback(int rate) {
    if (!alcIsExtensionPresent(nullptr, "ALC_SOFT_loopback"))
        return Error{"audio: this OpenAL has no loopback device (ALC_SOFT_loopback); OpenAL Soft (libopenal1) has"};
    auto open = reinterpret_cast<LPALCLOOPBACKOPENDEVICESOFT>(alcGetProcAddress(nullptr, "alcLoopbackOpenDeviceSOFT"));
    auto supported = reinterpret_cast<LPALCISRENDERFORMATSUPPORTEDSOFT>(
        alcGetProcAddress(nullptr, "alcIsRenderFormatSupportedSOFT"));
    std::unique_ptr<AudioRenderer> r(new AudioRenderer());
    r->rate_ = rate;
    r->al_ = std::make_unique<Al>();
    r->al_->render = reinterpret_cast<LPALCRENDERSAMPLESSOFT>(alcGetProcAddress(nullptr, "alcRenderSamplesSOFT"));
    if (!open || !supported || !r->al_->render) return Error{"audio: OpenAL's loopback functions are missing"};
    r->al_->device = open(nullptr);
    if (!r->al_->device) return Error{"audio: cannot open an OpenAL loopback device"};
    if (!supported(r->al_->device, rate, ALC_STEREO_SOFT, ALC_FLOAT_SOFT))
        return Error{"audio: OpenAL cannot render stereo float at " + std::to_string(rate) + " Hz"};
    const ALCint attrs[] = {ALC_FORMAT_CHANNELS_SOFT,
                            ALC_STEREO_SOFT,
                            ALC_FORMAT_TYPE_SOFT,
                            ALC_FLOAT_SOFT,
                            ALC_FREQUENCY,
                            rate,
                            ALC_HRTF_SOFT,
                            ALC_FALSE,
                            0};
    r->al_->context = alcCreateContext(r->al_->device, attrs);
    if (!r->al_->context || !alcMakeContextCurrent(r->al_->context))
        return Error{"audio: cannot create an OpenAL context"};
    alDopplerFactor(0.0f);  // positions jump between frames: no pitch shifts from them
    if (alIsExtensionPresent("AL_EXT_source_distance_model")) alEnable(AL_SOURCE_DISTANCE_MODEL);
    return r;
}

AudioRenderer::~AudioRenderer() {
    if (!al_ || !al_->context) return;
    alcMakeContextCurrent(al_->context);
    for (Source& s : sounds_) {
        alSourceStop(s.source);
        alDeleteSources(1, &s.source);
        alDeleteBuffers(1, &s.buffer);
    }
}

std::size_t AudioRenderer::add(const PointSound& sound) {
    alcMakeContextCurrent(al_->context);
    Source s;
    s.sound = sound;
    alGenBuffers(1, &s.buffer);
    const std::vector<float> none(1, 0.0f);
    const std::vector<float>& pcm = sound.samples && !sound.samples->empty() ? *sound.samples : none;
    // 16-bit PCM: every OpenAL takes it (float buffers are an extension).
    std::vector<std::int16_t> samples16(pcm.size());
    for (std::size_t i = 0; i < pcm.size(); ++i) samples16[i] = pcm16(pcm[i]);
    alBufferData(s.buffer, AL_FORMAT_MONO16, samples16.data(), static_cast<ALsizei>(samples16.size() * 2), rate_);
    alGenSources(1, &s.source);
    alSourcei(s.source, AL_BUFFER, static_cast<ALint>(s.buffer));
    alSourcei(s.source, AL_LOOPING, AL_TRUE);
    alSourcePlay(s.source);
    sounds_.push_back(s);
    return sounds_.size() - 1;
}

void AudioRenderer::set_listener(const glm::dvec3& p, const glm::dvec3& forward, const glm::dvec3& up) {
    alcMakeContextCurrent(al_->context);
    listener_ = p;
    alListener3f(AL_POSITION, static_cast<float>(p.x), static_cast<float>(p.y), static_cast<float>(p.z));
    const glm::dvec3 f = glm::normalize(forward), u = glm::normalize(up);
    const float orientation[6] = {static_cast<float>(f.x), static_cast<float>(f.y), static_cast<float>(f.z),
                                  static_cast<float>(u.x), static_cast<float>(u.y), static_cast<float>(u.z)};
    alListenerfv(AL_ORIENTATION, orientation);
}

void AudioRenderer::render(std::size_t frames, std::vector<float>& out) {
    alcMakeContextCurrent(al_->context);
    for (Source& s : sounds_) {
        const PointSound& p = s.sound;
        alSource3f(s.source, AL_POSITION, static_cast<float>(p.position.x), static_cast<float>(p.position.y),
                   static_cast<float>(p.position.z));
        double gain = p.gain;
        if (p.model == DistanceModel::table) {
            gain *= table_gain(p.distance_gain, glm::length(p.position - listener_));
            alSourcef(s.source, AL_ROLLOFF_FACTOR, 0.0f);  // the table's gain only
        } else {
            alSourcei(s.source, AL_DISTANCE_MODEL, al_model(p.model));
            alSourcef(s.source, AL_REFERENCE_DISTANCE, static_cast<float>(p.reference_distance));
            alSourcef(s.source, AL_ROLLOFF_FACTOR, static_cast<float>(p.rolloff));
            alSourcef(s.source, AL_MAX_DISTANCE, static_cast<float>(std::min(p.max_distance, 3e38)));
        }
        alSourcef(s.source, AL_GAIN, static_cast<float>(gain));
    }
    const std::size_t at = out.size();
    out.resize(at + frames * 2);
    al_->render(al_->device, out.data() + at, static_cast<ALCsizei>(frames));
}

namespace {

constexpr std::uint64_t kWavHeaderBytes = 44;
constexpr std::uint64_t kMaxWavDataBytes = 0xFFFFFFFFull - (kWavHeaderBytes - 8);  // RIFF's size is 32-bit

// The 44-byte header of a PCM WAVE file (RIFF, "fmt " of 16 bytes, "data") for `data_bytes`.
std::array<std::uint8_t, kWavHeaderBytes> wav_header(int rate, int channels, std::uint64_t data_bytes) {
    std::array<std::uint8_t, kWavHeaderBytes> h{};
    std::size_t at = 0;
    auto tag = [&](const char* t) {
        for (int i = 0; i < 4; ++i) h[at++] = static_cast<std::uint8_t>(t[i]);
    };
    auto le = [&](std::uint64_t v, int n) {
        for (int i = 0; i < n; ++i) h[at++] = static_cast<std::uint8_t>(v >> (8 * i));
    };
    const auto r = static_cast<std::uint64_t>(rate), c = static_cast<std::uint64_t>(channels);
    tag("RIFF");
    le(kWavHeaderBytes - 8 + data_bytes, 4);
    tag("WAVE");
    tag("fmt ");
    le(16, 4);
    le(1, 2);  // PCM
    le(c, 2);
    le(r, 4);
    le(r * c * 2, 4);  // bytes per second
    le(c * 2, 2);  // bytes per frame
    le(16, 2);
    tag("data");
    le(data_bytes, 4);
    return h;
}

}  // namespace

Result<WavWriter> WavWriter::create(const std::string& path, int rate, int channels) {
    if (rate <= 0 || channels <= 0 || channels > 16) return Error{"cannot write " + path + ": not a WAV layout"};
    auto f = OutputFile::create(path);
    if (!f) return f.error();
    WavWriter w(std::move(*f), rate, channels);
    if (auto s = w.file_.write(wav_header(rate, channels, 0)); !s) return s.error();
    return w;
}

Status WavWriter::append(std::span<const float> interleaved) {
    if ((samples_ + interleaved.size()) * 2 > kMaxWavDataBytes)
        return Error{"cannot write " + file_.path() + ": a WAV file holds at most 4 GiB of samples"};
    std::vector<std::uint8_t> bytes(interleaved.size() * 2);
    for (std::size_t i = 0; i < interleaved.size(); ++i) {
        const auto v = static_cast<std::uint16_t>(pcm16(interleaved[i]));
        bytes[2 * i] = static_cast<std::uint8_t>(v);
        bytes[2 * i + 1] = static_cast<std::uint8_t>(v >> 8);
    }
    samples_ += interleaved.size();
    return file_.write(bytes);
}

Status WavWriter::finish() {
    if (auto s = file_.write_at(0, wav_header(rate_, channels_, samples_ * 2)); !s) return s;
    return file_.commit();
}

}  // namespace vergence::runtime
