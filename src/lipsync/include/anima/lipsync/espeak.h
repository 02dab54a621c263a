#pragma once
// Synthetic speech with ground truth, for testing and scoring lip-sync: espeak-ng speaks a
// sentence (any of its voices: "en-us", "en-gb", "en-gb-scotland", "en-029", with variants such
// as "en-us+f3") and reports when each phoneme starts (libespeak-ng's phoneme events), mapped to
// ARPAbet phones, with stop closures moved to where the audio is silent (align_closures).
// A separate target (anima::lipsync_espeak): the lip-sync library itself does not need espeak.
#include <string>
#include <vector>

#include "anima/lipsync/audio.h"
#include "anima/lipsync/phones.h"

namespace anima::lipsync {

struct Spoken {
  Audio audio;                     // 22050 Hz mono
  std::vector<TimedPhone> phones;  // from the events, in time order, covering the audio
  std::vector<std::string> espeak_phonemes;  // the events' own names, in order (for reports)
  double median_closure_s = 0.0;   // what align_closures measured
};

struct SpeakOptions {
  std::string voice = "en-us";
  int words_per_minute = 175;  // espeak's default
  int pitch = 50;              // 0-100
};

// Thread-safe (espeak-ng is one global synthesizer: calls are serialized). Fails for an unknown
// voice or when espeak-ng's data is missing.
Result<Spoken> speak(const std::string& text, const SpeakOptions& options = {});

// Letter-to-sound: the phones espeak-ng would say for a word or phrase (en-us rules and
// dictionary), for words a pronouncing dictionary lacks. Empty when it says nothing.
std::vector<Phone> pronounce(const std::string& text, const std::string& voice = "en-us");

// ARPAbet phones for one espeak-ng English phoneme name ("aI" -> AY, "e@" -> EH R, "_" -> silence);
// empty for names that are only markers. Unknown names map to silence (and are listed by speak's
// caller through espeak_phonemes).
std::vector<Phone> phones_of_espeak(const std::string& name);

// espeak-ng's event for a stop (P, B, T, D, K, G) marks its release; the closure, when the lips
// (P, B) or tongue are shut and the audio is quiet, comes before it, inside the previous
// phoneme's span. This moves each stop's start back over the quiet run found right before its
// event in the audio (1 ms frames 20 dB under the level of speech for voiceless stops, silence
// or breath; 15 dB for voiced ones, a voice bar; at most 120 ms). Returns the median closure of
// the voiceless stops (seconds; 0 when there are none). speak() calls it.
double align_closures(Spoken& spoken);

}  // namespace anima::lipsync
