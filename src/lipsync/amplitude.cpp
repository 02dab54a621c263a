#include "anima/lipsync/amplitude.h"

#include <algorithm>
#include <cmath>

namespace anima::lipsync {

namespace {

std::vector<double> frame_db(const Audio& audio, double frame_s) {
  const std::size_t frame = std::max<std::size_t>(1, std::size_t(frame_s * audio.sample_rate));
  const std::size_t n = audio.samples.size() / frame;
  std::vector<double> db(n);
  for (std::size_t i = 0; i < n; ++i) {
    double e = 0.0;
    for (std::size_t k = 0; k < frame; ++k) e += double(audio.samples[i * frame + k]) * audio.samples[i * frame + k];
    db[i] = 10.0 * std::log10(e / double(frame) + 1e-12);
  }
  return db;
}

}  // namespace

std::vector<char> detect_voice(const Audio& audio, const VoiceOptions& o) {
  const std::vector<double> db = frame_db(audio, o.frame_s);
  std::vector<char> speech(db.size(), 0);
  if (db.empty()) return speech;
  std::vector<double> sorted = db;
  std::nth_element(sorted.begin(), sorted.begin() + std::ptrdiff_t(sorted.size() / 10), sorted.end());
  const double floor = std::max(sorted[sorted.size() / 10], -70.0);
  const int hangover = int(std::lround(o.hangover_s / o.frame_s)), min_pause = int(std::lround(o.min_pause_s / o.frame_s));
  int since = hangover + 1;
  for (std::size_t i = 0; i < db.size(); ++i) {
    since = db[i] > floor + o.speech_above_floor_db ? 0 : since + 1;
    speech[i] = since <= hangover;
  }
  // Close short pauses.
  for (std::size_t i = 0; i < speech.size();) {
    if (speech[i]) { ++i; continue; }
    std::size_t j = i;
    while (j < speech.size() && !speech[j]) ++j;
    if (i > 0 && j < speech.size() && int(j - i) < min_pause) std::fill(speech.begin() + std::ptrdiff_t(i), speech.begin() + std::ptrdiff_t(j), 1);
    i = j;
  }
  return speech;
}

std::vector<AudioPart> speech_parts(const Audio& audio, const SplitOptions& o) {
  const double duration = audio.duration_s();
  const std::vector<AudioPart> whole{{0.0, duration}};
  if (!(o.min_pause_s > 0.0) || !(o.margin_s >= 0.0) || duration <= 0.0) return whole;
  constexpr double kFrame = 0.01;
  VoiceOptions voice;
  voice.frame_s = kFrame;
  voice.speech_above_floor_db = o.above_floor_db;
  voice.min_pause_s = o.min_pause_s;  // shorter quiet runs count as speech
  const std::vector<char> speech = detect_voice(audio, voice);
  std::vector<AudioPart> parts;
  for (std::size_t i = 0; i < speech.size();) {
    if (!speech[i]) { ++i; continue; }
    std::size_t j = i;
    while (j < speech.size() && speech[j]) ++j;
    parts.push_back({double(i) * kFrame, double(j) * kFrame});
    i = j;
  }
  if (parts.empty()) return whole;
  // Quiet runs shorter than a pause at either end stay with their part; the rest of a pause is
  // cut, but for the margins.
  const double min_pause = double(std::lround(o.min_pause_s / kFrame)) * kFrame - 1e-9;
  parts.front().start_s = parts.front().start_s < min_pause ? 0.0 : parts.front().start_s - o.margin_s;
  parts.back().end_s = duration - parts.back().end_s < min_pause ? duration : parts.back().end_s + o.margin_s;
  for (std::size_t k = 0; k < parts.size(); ++k) {
    if (k > 0) parts[k].start_s -= o.margin_s;
    if (k + 1 < parts.size()) parts[k].end_s += o.margin_s;
    parts[k].start_s = std::clamp(parts[k].start_s, 0.0, duration);
    parts[k].end_s = std::clamp(parts[k].end_s, 0.0, duration);
  }
  // Margins wider than half a pause make parts overlap: those join.
  std::vector<AudioPart> joined;
  for (const AudioPart& p : parts) {
    if (!joined.empty() && p.start_s <= joined.back().end_s) joined.back().end_s = std::max(joined.back().end_s, p.end_s);
    else joined.push_back(p);
  }
  return joined;
}

MouthTrack amplitude_track(const Audio& audio, const VoiceOptions& voice, const AnimationOptions& animation) {
  const std::vector<double> db = frame_db(audio, voice.frame_s);
  const std::vector<char> speech = detect_voice(audio, voice);
  double peak = -120.0;
  for (std::size_t i = 0; i < db.size(); ++i)
    if (speech[i]) peak = std::max(peak, db[i]);
  MouthTrack raw;
  raw.duration_s = audio.duration_s();
  for (std::size_t i = 0; i < db.size(); ++i) {
    MouthShape s = MouthShape::kX;
    if (speech[i]) s = db[i] > peak - 6.0 ? MouthShape::kD : db[i] > peak - 15.0 ? MouthShape::kC : MouthShape::kB;
    raw.cues.push_back({double(i) * voice.frame_s, double(i + 1) * voice.frame_s, s});
  }
  MouthTrack track = normalized(std::move(raw));
  // Hold shapes long enough to read: fold the shortest too-short cue into its longer neighbour,
  // keeping speech speech (a short open shape next to a pause joins the speech side).
  for (;;) {
    std::size_t shortest = track.cues.size();
    for (std::size_t i = 0; i < track.cues.size(); ++i) {
      const double len = track.cues[i].end_s - track.cues[i].start_s;
      if (track.cues.size() > 1 && len < animation.min_shape_s &&
          (shortest == track.cues.size() || len < track.cues[shortest].end_s - track.cues[shortest].start_s))
        shortest = i;
    }
    if (shortest == track.cues.size()) break;
    const std::size_t i = shortest;
    const auto length = [&](std::size_t k) { return track.cues[k].end_s - track.cues[k].start_s; };
    const auto weight = [&](std::size_t k) {
      const bool same_kind = (track.cues[k].shape == MouthShape::kX) == (track.cues[i].shape == MouthShape::kX);
      return length(k) + (same_kind ? 1e6 : 0.0);
    };
    const bool left = i > 0 && (i + 1 >= track.cues.size() || weight(i - 1) >= weight(i + 1));
    if (left) track.cues[i - 1].end_s = track.cues[i].end_s;
    else track.cues[i + 1].start_s = track.cues[i].start_s;
    track.cues.erase(track.cues.begin() + std::ptrdiff_t(i));
    track = normalized(std::move(track));
  }
  return track;
}

}  // namespace anima::lipsync
