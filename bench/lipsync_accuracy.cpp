// The lip-sync accuracy benchmark: the 50-sentence corpus (lipsync_corpus.h) spoken by several
// espeak-ng voices, with ground truth from espeak's phoneme events (stop closures aligned to the
// audio), scored per 10 ms speech frame against the same animation rules applied to the true
// phones: accuracy, Cohen's kappa, +-40 ms accuracy, closed-lips hits on P/B/M (and how many of
// the output's closures are right), alignment failures, and CPU seconds per second of audio
// (model loading counted apart), for each voice and pooled. The constant-B floor is printed
// beside every score.
//   build/bench/lipsync_accuracy [--sentences 50] [--voices en-us,en,...] [--json]
// --pause S instead scores pairs of sentences S seconds apart (as many pairs as --sentences / 2),
// the long pause cut out (RecognizerOptions::split_pause_s) and not.
//   build/bench/lipsync_accuracy --pause 20 --sentences 20
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <ctime>
#include <cstdio>
#include <map>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "anima/lipsync/amplitude.h"
#include "anima/lipsync/espeak.h"
#include "anima/lipsync/recognizer.h"
#include "anima/lipsync/score.h"
#include "lipsync_corpus.h"

using namespace anima;
using namespace anima::lipsync;

namespace {

double cpu_seconds() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return double(t.tv_sec) + 1e-9 * double(t.tv_nsec);
}

// All sentences one after another, as one long track.
struct Pooled {
  MouthTrack truth, output;
  double audio_s = 0.0, cpu_s = 0.0;
  int failures = 0, sentences = 0;
  void add(const MouthTrack& t, const MouthTrack& o) {
    const double at = truth.duration_s;
    for (MouthCue c : t.cues) truth.cues.push_back({c.start_s + at, c.end_s + at, c.shape});
    for (MouthCue c : o.cues) output.cues.push_back({c.start_s + at, c.end_s + at, c.shape});
    truth.duration_s = output.duration_s = at + t.duration_s;
  }
};

nlohmann::json report(const char* name, Pooled& p) {
  p.truth = normalized(p.truth);
  p.output = normalized(p.output);
  const Score s = score(p.truth, p.output);
  const Score floor = score(p.truth, constant_track(p.truth, MouthShape::kB));
  std::printf("%-24s accuracy %.3f  kappa %.3f  +-40ms %.3f  closed lips %.3f (%d; %d shown, %.3f right)  failures %d/%d  CPU %.3f s per audio s   "
              "| floor (constant B): accuracy %.3f kappa %.3f +-40ms %.3f\n",
              name, s.accuracy, s.kappa, s.tolerant_accuracy, s.closed_lips_hit, s.closed_lips, s.closures_shown, s.closures_right, p.failures,
              p.sentences, p.cpu_s / p.audio_s, floor.accuracy, floor.kappa, floor.tolerant_accuracy);
  return {{"accuracy", s.accuracy},      {"kappa", s.kappa},         {"tolerant_accuracy", s.tolerant_accuracy},
          {"closed_lips_hit", s.closed_lips_hit}, {"closed_lips", s.closed_lips}, {"closures_shown", s.closures_shown},
          {"closures_right", s.closures_right}, {"frames", s.frames},
          {"alignment_failures", p.failures}, {"sentences", p.sentences}, {"cpu_per_audio_s", p.cpu_s / p.audio_s},
          {"floor_accuracy", floor.accuracy}, {"floor_kappa", floor.kappa}, {"floor_tolerant_accuracy", floor.tolerant_accuracy}};
}

// Recordings with a long pause: pairs of sentences (0 and 1, 2 and 3, ...; en-us) `pause_s` apart
// over a quiet room's noise (-60 dBFS), aligned and recognized with the pause cut out
// (RecognizerOptions::split_pause_s, the default) and without; both recognizers warmed first.
int time_pause(double pause_s, int pairs, bool json) {
  RecognizerOptions uncut;
  uncut.split_pause_s = 0.0;
  auto cut_recognizer = Recognizer::create(), uncut_recognizer = Recognizer::create(uncut);
  if (!cut_recognizer || !uncut_recognizer) {
    std::fprintf(stderr, "lipsync_accuracy: %s\n", (!cut_recognizer ? cut_recognizer : uncut_recognizer).error().message().c_str());
    return 1;
  }
  Recognizer* recognizers[2] = {&*cut_recognizer, &*uncut_recognizer};
  Pooled runs[2][2];  // [cut, uncut][aligned, recognized]
  std::mt19937 rng(5);
  std::normal_distribution<float> noise(0.0f, 0.001f);
  for (int k = 0; k < pairs; ++k) {
    const char* texts[2] = {bench::kLipsyncSentences[std::size_t(2 * k)], bench::kLipsyncSentences[std::size_t(2 * k + 1)]};
    auto a = speak(texts[0], {"en-us"});
    auto b = speak(texts[1], {"en-us"});
    if (!a || !b) {
      std::fprintf(stderr, "lipsync_accuracy: %s\n", (!a ? a : b).error().message().c_str());
      return 1;
    }
    Audio both = a->audio;
    for (std::size_t i = 0; i < std::size_t(pause_s * both.sample_rate); ++i) both.samples.push_back(noise(rng));
    const double b_at = both.duration_s();
    both.samples.insert(both.samples.end(), b->audio.samples.begin(), b->audio.samples.end());
    std::vector<TimedPhone> truth_phones = a->phones;
    for (TimedPhone p : b->phones) truth_phones.push_back({p.phone, p.start_s + b_at, p.end_s + b_at});
    const MouthTrack truth = animate(truth_phones, both.duration_s());
    const std::string dialog = std::string(texts[0]) + " " + texts[1];
    for (int r = 0; r < 2; ++r) {
      if (k == 0) (void)recognizers[r]->align(a->audio, texts[0]), (void)recognizers[r]->recognize(a->audio);  // loads the models
      for (int m = 0; m < 2; ++m) {
        const double t0 = cpu_seconds();
        auto phones = m == 0 ? recognizers[r]->align(both, dialog) : recognizers[r]->recognize(both);
        runs[r][m].cpu_s += cpu_seconds() - t0;
        runs[r][m].audio_s += both.duration_s();
        ++runs[r][m].sentences;
        if (!phones) ++runs[r][m].failures;
        runs[r][m].add(truth, phones ? animate(*phones, both.duration_s()) : constant_track(truth, MouthShape::kX));
      }
    }
    std::fprintf(stderr, "\rlipsync_accuracy: %d/%d", k + 1, pairs);
  }
  std::fprintf(stderr, "\n");
  std::printf("%d pairs of sentences (en-us) %.1f s apart over -60 dBFS noise:\n", pairs, pause_s);
  nlohmann::json out;
  out["pause_s"] = pause_s;
  out["pairs"] = pairs;
  const char* names[2][2] = {{"  aligned, pause cut out", "  recognized, pause cut out"}, {"  aligned, not cut", "  recognized, not cut"}};
  const char* keys[2][2] = {{"aligned_cut", "recognized_cut"}, {"aligned_uncut", "recognized_uncut"}};
  for (int m = 0; m < 2; ++m)
    for (int r = 0; r < 2; ++r) out[keys[r][m]] = report(names[r][m], runs[r][m]);
  if (json) std::printf("%s\n", out.dump(2).c_str());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Lip-sync accuracy on espeak-ng speech with known phone timings"};
  int sentences = int(bench::kLipsyncSentences.size());
  std::string voices = "en-us,en,en-us+f3,en-gb-scotland,en-029";
  bool json = false;
  app.add_option("--sentences", sentences, "How many of the 50 sentences")->check(CLI::Range(1, 50));
  app.add_option("--voices", voices, "espeak-ng voices, comma-separated");
  app.add_flag("--json", json, "Print the scores as JSON too");
  double pause_s = 0.0;
  app.add_option("--pause", pause_s, "Instead score pairs of sentences this many seconds apart, the pause cut out and not")->check(CLI::Range(0.0, 600.0));
  CLI11_PARSE(app, argc, argv);
  if (pause_s > 0.0) return time_pause(pause_s, std::min(25, std::max(1, sentences / 2)), json);

  const double load_start = cpu_seconds();
  auto recognizer = Recognizer::create();
  if (!recognizer) {
    std::fprintf(stderr, "lipsync_accuracy: %s\n", recognizer.error().message().c_str());
    return 1;
  }
  // Load both models before timing.
  Audio warm;
  warm.sample_rate = 16000;
  warm.samples.assign(1600, 0.0f);
  (void)recognizer->recognize(warm);
  (void)recognizer->align(warm, "a");
  const double load_s = cpu_seconds() - load_start;

  Pooled aligned, recognized, amplitude;
  std::map<std::string, std::pair<Pooled, Pooled>> per_voice;  // aligned, recognized
  std::vector<std::string> voice_list;
  for (std::stringstream ss(voices); ss.good();) {
    std::string v;
    std::getline(ss, v, ',');
    if (!v.empty()) voice_list.push_back(v);
  }
  int done = 0;
  const int total = sentences * int(voice_list.size());
  for (const std::string& voice : voice_list)
    for (int i = 0; i < sentences; ++i) {
      const char* text = bench::kLipsyncSentences[std::size_t(i)];
      auto spoken = speak(text, {voice});
      if (!spoken) {
        std::fprintf(stderr, "lipsync_accuracy: %s\n", spoken.error().message().c_str());
        return 1;
      }
      const double duration = spoken->audio.duration_s();
      const MouthTrack truth = animate(spoken->phones, duration);
      // One method on this utterance: timed, scored; a failure scores as silence.
      const auto run = [&](Pooled& into, Pooled& voice_into, auto&& method) {
        const double t0 = cpu_seconds();
        auto phones = method();
        const double cpu = cpu_seconds() - t0;
        const MouthTrack output = phones ? animate(*phones, duration) : constant_track(truth, MouthShape::kX);
        for (Pooled* p : {&into, &voice_into}) {
          p->cpu_s += cpu;
          ++p->sentences;
          if (!phones) ++p->failures;
          p->add(truth, output);
          p->audio_s += duration;
        }
      };
      auto& [voice_aligned, voice_recognized] = per_voice[voice];
      run(aligned, voice_aligned, [&] { return recognizer->align(spoken->audio, text); });
      run(recognized, voice_recognized, [&] { return recognizer->recognize(spoken->audio); });
      {
        const double t0 = cpu_seconds();
        const MouthTrack track = amplitude_track(spoken->audio);
        amplitude.cpu_s += cpu_seconds() - t0;
        ++amplitude.sentences;
        amplitude.add(truth, track);
        amplitude.audio_s += duration;
      }
      ++done;
      std::fprintf(stderr, "\rlipsync_accuracy: %d/%d", done, total);
    }
  std::fprintf(stderr, "\n");
  std::printf("%d sentences x %zu voices (%s), %.1f s of speech; models loaded in %.2f s CPU\n", sentences, voice_list.size(), voices.c_str(),
              aligned.audio_s, load_s);
  nlohmann::json out;
  // Each voice apart: the en-us model and CMUdict are American, and the other accents score lower.
  if (voice_list.size() > 1)
    for (const std::string& voice : voice_list) {
      auto& [a, r] = per_voice[voice];
      const std::string name_a = "  " + voice + " aligned", name_r = "  " + voice + " recognized";
      out["per_voice"][voice]["with_transcript"] = report(name_a.c_str(), a);
      out["per_voice"][voice]["without_transcript"] = report(name_r.c_str(), r);
    }
  out["with_transcript"] = report("aligned", aligned);
  out["without_transcript"] = report("recognized", recognized);
  out["amplitude"] = report("amplitude", amplitude);
  out["audio_s"] = aligned.audio_s;
  out["model_load_cpu_s"] = load_s;
  if (json) std::printf("%s\n", out.dump(2).c_str());
  return 0;
}
