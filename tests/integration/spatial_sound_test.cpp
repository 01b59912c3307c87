// Spatial sound through OpenAL Soft's loopback device, against the formulas: Java 3D's
// distance-gain table and OpenAL 1.1's distance models (specification, section 3.4), by
// hand; the level a 1 kHz tone reaches the listener with at two distances must fall by the
// ratio of their gains; a source to the right is louder on the right; the same run mixes the
// same samples; and `demo --audio` writes a WAV file whose length is the run's.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <iterator>

#include "runtime/audio/spatial_sound.h"
#include "tests/support/process.h"

namespace vergence::test {
namespace {

using namespace runtime;

TEST(SpatialSound, TableGainIsPiecewiseLinearAndClamped) {
    const std::vector<glm::dvec2> t = {{1, 1}, {5, 0.5}, {10, 0}};
    EXPECT_DOUBLE_EQ(table_gain(t, 0.5), 1.0);  // nearer than the first distance
    EXPECT_DOUBLE_EQ(table_gain(t, 3), 0.75);  // halfway from 1 to 5
    EXPECT_DOUBLE_EQ(table_gain(t, 7.5), 0.25);  // halfway from 5 to 10
    EXPECT_DOUBLE_EQ(table_gain(t, 20), 0.0);  // beyond the last
    EXPECT_DOUBLE_EQ(table_gain({}, 20), 1.0);  // no table: no attenuation
}

TEST(SpatialSound, OpenAlDistanceModels) {
    // Inverse: ref / (ref + rolloff (d - ref)); clamped first clamps d to [ref, max].
    EXPECT_DOUBLE_EQ(openal_gain(DistanceModel::inverse, 4, 2, 1, 1e30), 0.5);
    EXPECT_DOUBLE_EQ(openal_gain(DistanceModel::inverse_clamped, 1, 2, 1, 1e30), 1.0);
    EXPECT_DOUBLE_EQ(openal_gain(DistanceModel::inverse_clamped, 30, 2, 1, 10), 2.0 / 10);
    // Linear: 1 - rolloff (d - ref) / (max - ref).
    EXPECT_DOUBLE_EQ(openal_gain(DistanceModel::linear_clamped, 6, 1, 1, 11), 0.5);
    // Exponent: (d / ref)^-rolloff.
    EXPECT_DOUBLE_EQ(openal_gain(DistanceModel::exponent, 4, 1, 2, 1e30), 1.0 / 16);
}

std::shared_ptr<const std::vector<float>> tone() {
    auto v = std::make_shared<std::vector<float>>(48000);
    for (std::size_t i = 0; i < v->size(); ++i)
        (*v)[i] = static_cast<float>(0.5 * std::sin(2 * M_PI * 1000 * i / 48000.0));
    return v;
}

struct Level {
    double left, right;
};

// The RMS level of each channel for a tone at `at`, the listener at the origin looking
// down -z, after the renderer settles (its gain ramps over the first samples).
Level level(PointSound s, const glm::dvec3& at) {
    auto r = AudioRenderer::create_loopback();
    if (!r) {
        ADD_FAILURE() << r.error().message;
        return {};
    }
    s.samples = tone();
    s.position = at;
    (*r)->add(s);
    (*r)->set_listener({0, 0, 0}, {0, 0, -1}, {0, 1, 0});
    std::vector<float> out;
    (*r)->render(4800, out);
    out.clear();
    (*r)->render(9600, out);
    double l = 0, rr = 0;
    for (std::size_t i = 0; i < out.size(); i += 2) l += out[i] * out[i], rr += out[i + 1] * out[i + 1];
    return {std::sqrt(l / 9600), std::sqrt(rr / 9600)};
}

TEST(SpatialSound, LevelsFallAsTheTableAndTheModelsSay) {
    PointSound table;
    table.distance_gain = {{1, 1}, {8, 0.2}};
    // Gains 1 - 0.8 (1 / 7) at 2 and 1 - 0.8 (5 / 7) at 6.
    const Level near = level(table, {0, 0, -2}), far = level(table, {0, 0, -6});
    ASSERT_GT(far.left, 1e-4);
    EXPECT_NEAR(near.left / far.left, (1 - 0.8 / 7) / (1 - 0.8 * 5 / 7), 0.01);
    EXPECT_NEAR(near.left, near.right, 1e-6);  // straight ahead: both ears alike
    PointSound inverse;
    inverse.model = DistanceModel::inverse_clamped;
    inverse.reference_distance = 1;
    const Level a = level(inverse, {0, 0, -2}), b = level(inverse, {0, 0, -8});
    EXPECT_NEAR(a.left / b.left, 0.5 / 0.125, 0.04);
    // A source as far to the right as the table's at 2: louder on the right.
    const Level right = level(table, {2, 0, 0});
    EXPECT_GT(right.right, 2 * right.left);
}

TEST(SpatialSound, TheSameRunMixesTheSameSamples) {
    auto run = [] {
        auto r = AudioRenderer::create_loopback();
        EXPECT_TRUE(r);
        PointSound s;
        s.samples = tone();
        s.position = {1, 0, -3};
        (*r)->add(s);
        std::vector<float> out;
        for (int f = 0; f < 10; ++f) {
            (*r)->sound(0).position.x = 1 - 0.2 * f;  // moving past
            (*r)->render(533, out);
        }
        return out;
    };
    EXPECT_EQ(run(), run());
}

// The RIFF WAVE layout (Microsoft's "Multimedia Programming Interface and Data
// Specifications 1.0": RIFF size, a 16-byte fmt chunk, data), written out by hand, for two
// stereo frames streamed in two pieces; 16-bit PCM of 0.5 is round(0.5 * 32767) = 16384,
// values past +-1 clip to +-32767.
TEST(SpatialSound, WavWriterStreamsAndFillsTheHeaderAtTheEnd) {
    const std::string path = scratch_dir("wav_writer") + "/two.wav";
    auto w = runtime::WavWriter::create(path, 48000);
    ASSERT_TRUE(w) << w.error().message;
    const std::vector<float> first = {0.5f, -0.5f}, second = {1.5f, -2.0f};
    ASSERT_TRUE(w->append(first));
    ASSERT_TRUE(w->append(second));
    EXPECT_EQ(w->frames(), 2u);
    EXPECT_FALSE(std::ifstream(path).good());  // not in place before it is finished
    ASSERT_TRUE(w->finish());
    std::ifstream in(path, std::ios::binary);
    const std::vector<unsigned char> got{std::istreambuf_iterator<char>(in), {}};
    const std::vector<unsigned char> want = {
        'R',  'I',  'F',  'F', 44, 0, 0, 0, 'W',  'A',  'V',  'E',
        'f',  'm',  't',  ' ', 16, 0, 0, 0, 1,    0,    2,    0,  // PCM, two channels
        0x80, 0xBB, 0,    0,  // 48000 Hz
        0x00, 0xEE, 0x02, 0,  // 192000 bytes per second
        4,    0,    16,   0,  // 4 bytes per frame, 16 bits
        'd',  'a',  't',  'a', 8,  0, 0, 0, 0x00, 0x40, 0x00, 0xC0,  // 16384, -16384
        0xFF, 0x7F, 0x01, 0x80};  // 32767, -32767
    EXPECT_EQ(got, want);
}

// 90 frames at 90 Hz: one second, 48,000 stereo 16-bit frames after a 44-byte header; the
// helicopter's rotor is heard; two runs write the same bytes.
TEST(SpatialSound, DemoWritesTheRunsAudio) {
    const std::string dir = scratch_dir("demo_audio");
    auto read = [](const std::string& p) {
        std::ifstream in(p, std::ios::binary);
        return std::vector<char>(std::istreambuf_iterator<char>(in), {});
    };
    for (const char* name : {"a.wav", "b.wav"}) {
        const auto r = run_process({vergence_binary(), "demo", "helicopter", "--headless", "--frames", "90", "--size",
                                    "64x36", "--no-frames", "--out", dir + "/out", "--audio", dir + "/" + name});
        ASSERT_EQ(r.exit_code, 0) << r.err;
    }
    const auto a = read(dir + "/a.wav"), b = read(dir + "/b.wav");
    ASSERT_EQ(a.size(), 44u + 48000u * 4);
    EXPECT_EQ(std::string(a.data(), 4), "RIFF");
    EXPECT_EQ(std::string(a.data() + 8, 8), "WAVEfmt ");
    EXPECT_EQ(a, b);
    long loud = 0;
    for (std::size_t i = 44; i + 1 < a.size(); i += 2) {
        const auto v =
            static_cast<std::int16_t>(static_cast<unsigned char>(a[i]) | static_cast<unsigned char>(a[i + 1]) << 8);
        loud += std::abs(v) > 1000;
    }
    EXPECT_GT(loud, 1000);
    // A file that cannot be written is said before the run.
    const auto bad = run_process({vergence_binary(), "demo", "helicopter", "--headless", "--frames", "2", "--size",
                                  "32x18", "--out", dir + "/bad", "--audio", dir + "/no/such/dir/x.wav"});
    EXPECT_EQ(bad.exit_code, 2);
    EXPECT_NE(bad.err.find("no/such/dir does not exist; create it first"), std::string::npos) << bad.err;
}

}  // namespace
}  // namespace vergence::test
