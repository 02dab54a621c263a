// Audio through libsndfile (reading, writing) and libsamplerate (rate conversion).
#include "anima/lipsync/audio_io.h"

#include <samplerate.h>
#include <sndfile.h>

#include <algorithm>
#include <cstring>
#include <system_error>

namespace anima::lipsync {

namespace {

std::string format_name(int format) {
  SF_FORMAT_INFO major{}, sub{};
  major.format = format & SF_FORMAT_TYPEMASK;
  sub.format = format & SF_FORMAT_SUBMASK;
  const bool has_major = sf_command(nullptr, SFC_GET_FORMAT_INFO, &major, sizeof(major)) == 0;
  const bool has_sub = sf_command(nullptr, SFC_GET_FORMAT_INFO, &sub, sizeof(sub)) == 0;
  std::string name = has_major && major.name ? major.name : "unknown format";
  if (has_sub && sub.name) name += std::string(", ") + sub.name;
  return name;
}

// Reads every frame of an open file, mixing channels down by their mean.
Result<Audio> read_open(SNDFILE* file, const SF_INFO& sf, const std::string& name, AudioInfo* info) {
  if (sf.channels < 1) return make_error("the audio has no channels", {}, name);
  if (sf.samplerate < 1000 || sf.samplerate > 384000)
    return make_error("unsupported sample rate " + std::to_string(sf.samplerate) + " Hz (expected 1000 to 384000)", {}, name);
  Audio audio;
  audio.sample_rate = sf.samplerate;
  if (sf.frames > 0 && sf.frames < (std::int64_t(1) << 31)) audio.samples.reserve(std::size_t(sf.frames));
  // Blocks rather than the header's frame count: damaged files may claim more than they hold.
  constexpr sf_count_t kBlock = 4096;
  std::vector<float> block(std::size_t(kBlock) * std::size_t(sf.channels));
  for (;;) {
    const sf_count_t got = sf_readf_float(file, block.data(), kBlock);
    if (got <= 0) break;
    for (sf_count_t f = 0; f < got; ++f) {
      float sum = 0.0f;
      for (int c = 0; c < sf.channels; ++c) sum += block[std::size_t(f) * std::size_t(sf.channels) + std::size_t(c)];
      audio.samples.push_back(sum / float(sf.channels));
    }
  }
  if (sf_error(file) != SF_ERR_NO_ERROR) return make_error(std::string("cannot read the audio: ") + sf_strerror(file), {}, name);
  if (info) *info = {sf.samplerate, sf.channels, std::int64_t(audio.samples.size()), format_name(sf.format)};
  return audio;
}

// libsndfile's virtual I/O over a byte span.
struct Memory {
  std::span<const std::uint8_t> bytes;
  sf_count_t at = 0;
};
sf_count_t mem_length(void* user) { return sf_count_t(static_cast<Memory*>(user)->bytes.size()); }
sf_count_t mem_seek(sf_count_t offset, int whence, void* user) {
  auto* m = static_cast<Memory*>(user);
  const sf_count_t size = sf_count_t(m->bytes.size());
  sf_count_t to = whence == SEEK_SET ? offset : whence == SEEK_CUR ? m->at + offset : size + offset;
  m->at = std::clamp<sf_count_t>(to, 0, size);
  return m->at;
}
sf_count_t mem_read(void* out, sf_count_t count, void* user) {
  auto* m = static_cast<Memory*>(user);
  const sf_count_t n = std::clamp<sf_count_t>(count, 0, sf_count_t(m->bytes.size()) - m->at);
  if (n > 0) std::memcpy(out, m->bytes.data() + m->at, std::size_t(n));
  m->at += n;
  return n;
}
sf_count_t mem_write(const void*, sf_count_t, void*) { return 0; }
sf_count_t mem_tell(void* user) { return static_cast<Memory*>(user)->at; }

int subformat_of(SampleFormat f) {
  switch (f) {
    case SampleFormat::kPcm8: return SF_FORMAT_PCM_U8;  // WAV's 8-bit is unsigned
    case SampleFormat::kPcm16: return SF_FORMAT_PCM_16;
    case SampleFormat::kPcm24: return SF_FORMAT_PCM_24;
    case SampleFormat::kPcm32: return SF_FORMAT_PCM_32;
    case SampleFormat::kFloat32: return SF_FORMAT_FLOAT;
    case SampleFormat::kFloat64: return SF_FORMAT_DOUBLE;
  }
  return SF_FORMAT_PCM_16;
}

}  // namespace

Result<Audio> read_audio(const std::filesystem::path& path, AudioInfo* info) {
  SF_INFO sf{};
  SNDFILE* file = sf_open(path.c_str(), SFM_READ, &sf);
  if (!file) {
    std::error_code ec;
    if (!std::filesystem::exists(path, ec)) return make_error("no such file", {}, path.string());
    return make_error(std::string("not audio libsndfile can read: ") + sf_strerror(nullptr), {}, path.string());
  }
  Result<Audio> r = read_open(file, sf, path.string(), info);
  sf_close(file);
  return r;
}

Result<Audio> read_audio(std::span<const std::uint8_t> bytes, const std::string& name, AudioInfo* info) {
  Memory memory{bytes};
  SF_VIRTUAL_IO io{mem_length, mem_seek, mem_read, mem_write, mem_tell};
  SF_INFO sf{};
  SNDFILE* file = sf_open_virtual(&io, SFM_READ, &sf, &memory);
  if (!file) return make_error(std::string("not audio libsndfile can read: ") + sf_strerror(nullptr), {}, name);
  Result<Audio> r = read_open(file, sf, name, info);
  sf_close(file);
  return r;
}

Status write_wav(const std::filesystem::path& path, const Audio& audio, SampleFormat format, int channels) {
  if (audio.sample_rate < 1000 || audio.sample_rate > 384000) return make_error("cannot write audio at " + std::to_string(audio.sample_rate) + " Hz", {}, path.string());
  if (channels < 1 || channels > 8) return make_error("cannot write " + std::to_string(channels) + " channels", {}, path.string());
  SF_INFO sf{};
  sf.samplerate = audio.sample_rate;
  sf.channels = channels;
  sf.format = SF_FORMAT_WAV | subformat_of(format);
  std::filesystem::path tmp = path;
  tmp += ".tmp";
  SNDFILE* file = sf_open(tmp.c_str(), SFM_WRITE, &sf);
  if (!file) return make_error(std::string("cannot write: ") + sf_strerror(nullptr), {}, path.string());
  // Full scale stays full scale in integer formats (libsndfile scales floats by 32767-ish and
  // clips; keep inside +-1).
  sf_command(file, SFC_SET_CLIPPING, nullptr, SF_TRUE);
  std::vector<float> frames(audio.samples.size() * std::size_t(channels));
  for (std::size_t i = 0; i < audio.samples.size(); ++i)
    for (int c = 0; c < channels; ++c) frames[i * std::size_t(channels) + std::size_t(c)] = audio.samples[i];
  const sf_count_t wrote = sf_writef_float(file, frames.data(), sf_count_t(audio.samples.size()));
  const int closed = sf_close(file);
  std::error_code ec;
  if (wrote != sf_count_t(audio.samples.size()) || closed != 0) {
    std::filesystem::remove(tmp, ec);
    return make_error("cannot write all the samples", {}, path.string());
  }
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    std::filesystem::remove(tmp, ec);
    return make_error("cannot move the written file into place: " + ec.message(), {}, path.string());
  }
  return ok();
}

Result<Audio> resample(const Audio& audio, int rate) {
  if (rate < 1000 || rate > 384000) return make_error("cannot resample to " + std::to_string(rate) + " Hz (expected 1000 to 384000)");
  if (audio.sample_rate < 1000) return make_error("the audio has no valid sample rate");
  if (rate == audio.sample_rate || audio.samples.empty()) {
    Audio same = audio;
    same.sample_rate = rate;
    return same;
  }
  const double ratio = double(rate) / double(audio.sample_rate);
  Audio out;
  out.sample_rate = rate;
  out.samples.resize(std::size_t(double(audio.samples.size()) * ratio) + 64);
  SRC_DATA data{};
  data.data_in = audio.samples.data();
  data.input_frames = long(audio.samples.size());
  data.data_out = out.samples.data();
  data.output_frames = long(out.samples.size());
  data.src_ratio = ratio;
  data.end_of_input = 1;
  if (const int e = src_simple(&data, SRC_SINC_MEDIUM_QUALITY, 1); e != 0) return make_error(std::string("resampling failed: ") + src_strerror(e));
  out.samples.resize(std::size_t(data.output_frames_gen));
  return out;
}

}  // namespace anima::lipsync
