#pragma once
// Speech audio files for lip-sync (target anima::lipsync_audio): any file libsndfile reads (WAV at any rate, mono or stereo, 8-32
// bit integer or float; also AIFF, FLAC, ...) mixed down to mono float samples, and resampled
// (libsamplerate's band-limited sinc) to the rate a recognizer wants.
#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <vector>

#include "anima/core/result.h"
#include "anima/lipsync/audio.h"

namespace anima::lipsync {

// What the file held before it was mixed down.
struct AudioInfo {
  int sample_rate = 0;
  int channels = 0;
  std::int64_t frames = 0;
  std::string format;  // "WAV, 16-bit PCM"
};

// Fails with the file's name and libsndfile's reason for anything it cannot read (not audio,
// a damaged header, no channels), and for rates outside [1000, 384000] Hz.
Result<Audio> read_audio(const std::filesystem::path& path, AudioInfo* info = nullptr);
// The same from bytes in memory (tests, fuzzing); `name` is used in errors.
Result<Audio> read_audio(std::span<const std::uint8_t> bytes, const std::string& name = "<memory>", AudioInfo* info = nullptr);

enum class SampleFormat { kPcm8, kPcm16, kPcm24, kPcm32, kFloat32, kFloat64 };
// Writes a WAV (all channels the same mono signal when channels > 1), atomically: to a
// temporary file renamed into place.
Status write_wav(const std::filesystem::path& path, const Audio& audio, SampleFormat format = SampleFormat::kPcm16, int channels = 1);

// Band-limited resampling to `rate` Hz (the same audio when the rates match).
Result<Audio> resample(const Audio& audio, int rate);

}  // namespace anima::lipsync
