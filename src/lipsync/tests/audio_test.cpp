// Audio in: every WAV sample format at several rates, mono and stereo, read back as the same
// signal; damaged and foreign files are clear errors; resampling keeps pitch and level.
#include <gtest/gtest.h>

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <random>

#include "anima/lipsync/audio_io.h"

namespace {

using namespace anima;
using namespace anima::lipsync;
namespace fs = std::filesystem;

Audio sine(int rate, double hz, double seconds, float amplitude) {
  Audio a;
  a.sample_rate = rate;
  a.samples.resize(std::size_t(rate * seconds));
  for (std::size_t i = 0; i < a.samples.size(); ++i) a.samples[i] = amplitude * float(std::sin(2.0 * std::numbers::pi * hz * double(i) / rate));
  return a;
}

// Frequency from upward zero crossings; level as RMS.
double frequency(const Audio& a) {
  int up = 0;
  std::size_t first = 0, last = 0;
  for (std::size_t i = 1; i < a.samples.size(); ++i)
    if (a.samples[i - 1] < 0.0f && a.samples[i] >= 0.0f) {
      if (up == 0) first = i;
      last = i;
      ++up;
    }
  return up > 1 ? (up - 1) * double(a.sample_rate) / double(last - first) : 0.0;
}
double rms(const Audio& a, std::size_t skip = 0) {
  double sum = 0.0;
  std::size_t n = 0;
  for (std::size_t i = skip; i + skip < a.samples.size(); ++i, ++n) sum += double(a.samples[i]) * a.samples[i];
  return n ? std::sqrt(sum / double(n)) : 0.0;
}

fs::path temp(const std::string& name) { return fs::temp_directory_path() / ("anima_lipsync_" + std::to_string(::getpid()) + "_" + name); }

TEST(Audio, EveryWavFormatRateAndChannelCountReadsBackTheSameSignal) {
  const struct {
    SampleFormat format;
    const char* name;
    double tolerance;  // quantization
  } formats[] = {{SampleFormat::kPcm8, "8-bit", 1.0 / 64}, {SampleFormat::kPcm16, "16-bit", 1e-4}, {SampleFormat::kPcm24, "24-bit", 1e-6},
                 {SampleFormat::kPcm32, "32-bit", 1e-6},  {SampleFormat::kFloat32, "32-bit float", 1e-7}, {SampleFormat::kFloat64, "64-bit float", 1e-7}};
  for (const int rate : {8000, 16000, 22050, 44100, 48000})
    for (const auto& f : formats)
      for (const int channels : {1, 2}) {
        const Audio original = sine(rate, 440.0, 0.25, 0.5f);
        const fs::path p = temp("fmt.wav");
        ASSERT_TRUE(write_wav(p, original, f.format, channels).has_value());
        AudioInfo info;
        auto back = read_audio(p, &info);
        fs::remove(p);
        ASSERT_TRUE(back.has_value()) << back.error().message();
        const std::string what = std::string(f.name) + " " + std::to_string(rate) + " Hz x" + std::to_string(channels);
        EXPECT_EQ(back->sample_rate, rate) << what;
        EXPECT_EQ(info.channels, channels) << what;
        EXPECT_NE(info.format.find("WAV"), std::string::npos) << info.format;
        ASSERT_EQ(back->samples.size(), original.samples.size()) << what;
        float worst = 0.0f;
        for (std::size_t i = 0; i < original.samples.size(); ++i) worst = std::max(worst, std::abs(back->samples[i] - original.samples[i]));
        EXPECT_LT(worst, f.tolerance) << what;
        EXPECT_NEAR(frequency(*back), 440.0, 1.0) << what;
      }
}

TEST(Audio, StereoIsMixedDownByTheMean) {
  // A hand-made stereo file: left +0.5, right -0.25 -> mono 0.125.
  const fs::path p = temp("stereo.wav");
  Audio a;
  a.sample_rate = 16000;
  a.samples.assign(1000, 0.5f);
  ASSERT_TRUE(write_wav(p, a, SampleFormat::kFloat32, 2).has_value());
  // Rewrite the right channel through the bytes: float frames after the 44-byte header
  // (libsndfile's canonical WAVE header for float adds a fact chunk, so find "data").
  std::ifstream in(p, std::ios::binary);
  std::vector<char> bytes((std::istreambuf_iterator<char>(in)), {});
  in.close();
  std::size_t data = 0;
  for (std::size_t i = 0; i + 8 < bytes.size(); ++i)
    if (std::equal(bytes.begin() + std::ptrdiff_t(i), bytes.begin() + std::ptrdiff_t(i) + 4, "data")) data = i + 8;
  ASSERT_GT(data, 0u);
  for (std::size_t f = 0; f < 1000; ++f) {
    const float right = -0.25f;
    std::memcpy(&bytes[data + f * 8 + 4], &right, 4);
  }
  auto back = read_audio(std::span(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size()), "stereo.wav");
  fs::remove(p);
  ASSERT_TRUE(back.has_value()) << back.error().message();
  ASSERT_EQ(back->samples.size(), 1000u);
  EXPECT_FLOAT_EQ(back->samples[500], 0.125f);
}

TEST(Audio, GarbageAndDamagedFilesAreClearErrors) {
  // Not audio at all, an empty file, a RIFF header with nothing after it, random bytes, a WAV
  // cut inside its header: each an error naming the file; a missing file says so.
  std::mt19937 rng(7);
  std::vector<std::uint8_t> random(4096);
  for (auto& b : random) b = std::uint8_t(rng());
  const std::string text = "this is not a sound file\n";
  const std::vector<std::uint8_t> riff = {'R', 'I', 'F', 'F', 0x24, 0, 0, 0, 'W', 'A', 'V', 'E'};
  const fs::path good = temp("good.wav");
  ASSERT_TRUE(write_wav(good, sine(16000, 200.0, 0.1, 0.3f)).has_value());
  std::ifstream in(good, std::ios::binary);
  std::vector<std::uint8_t> wav((std::istreambuf_iterator<char>(in)), {});
  in.close();
  fs::remove(good);
  const std::vector<std::uint8_t> cut(wav.begin(), wav.begin() + 20);
  for (const auto& [bytes, what] : std::vector<std::pair<std::vector<std::uint8_t>, std::string>>{
           {std::vector<std::uint8_t>(text.begin(), text.end()), "text"}, {{}, "empty"}, {riff, "bare RIFF"}, {random, "random"}, {cut, "cut header"}}) {
    const fs::path p = temp("bad.wav");
    {
      std::ofstream out(p, std::ios::binary);
      out.write(reinterpret_cast<const char*>(bytes.data()), std::streamsize(bytes.size()));
    }
    auto r = read_audio(p);
    fs::remove(p);
    ASSERT_FALSE(r.has_value()) << what;
    EXPECT_NE(r.error().message().find("bad.wav"), std::string::npos) << r.error().message();
    EXPECT_NE(r.error().message().find("not audio"), std::string::npos) << what << ": " << r.error().message();
    // The same bytes from memory.
    EXPECT_FALSE(read_audio(std::span(bytes), "bad.wav").has_value()) << what;
  }
  auto missing = read_audio(temp("missing.wav"));
  ASSERT_FALSE(missing.has_value());
  EXPECT_NE(missing.error().message().find("no such file"), std::string::npos) << missing.error().message();
  // A WAV whose data is cut short reads what is there (libsndfile trusts the file's size).
  const std::vector<std::uint8_t> short_data(wav.begin(), wav.begin() + std::ptrdiff_t(wav.size() / 2));
  auto half = read_audio(std::span(short_data), "half.wav");
  ASSERT_TRUE(half.has_value()) << half.error().message();
  EXPECT_NEAR(double(half->samples.size()), 800.0, 30.0);
}

TEST(Audio, ResamplingKeepsPitchLevelAndLength) {
  for (const auto& [from, to] : {std::pair{44100, 16000}, std::pair{22050, 16000}, std::pair{8000, 16000}, std::pair{48000, 16000}}) {
    const Audio a = sine(from, 1000.0, 1.0, 0.5f);
    auto r = resample(a, to);
    ASSERT_TRUE(r.has_value()) << r.error().message();
    EXPECT_EQ(r->sample_rate, to);
    EXPECT_NEAR(double(r->samples.size()), double(to), 2.0) << from;
    EXPECT_NEAR(frequency(*r), 1000.0, 1.0) << from;
    EXPECT_NEAR(rms(*r, std::size_t(to / 50)), 0.5 / std::sqrt(2.0), 0.005) << from;
  }
  // Above the new Nyquist frequency a tone is filtered out, not folded back.
  auto high = resample(sine(44100, 12000.0, 0.5, 0.5f), 16000);
  ASSERT_TRUE(high.has_value());
  EXPECT_LT(rms(*high, 400), 0.01);
  EXPECT_FALSE(resample(sine(16000, 100.0, 0.1, 0.5f), 10).has_value());
}

}  // namespace
