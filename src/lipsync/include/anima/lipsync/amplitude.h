#pragma once
// Lip-sync without a speech model (the book's approach): voice activity from the audio's energy,
// and the mouth's opening from its loudness. Language-independent and fast, but it cannot tell
// an "oo" from an "ee" or see closed lips: the fallback when no recognizer model is installed.
#include <vector>

#include "anima/lipsync/audio.h"
#include "anima/lipsync/mouth.h"
#include "anima/lipsync/phones.h"

namespace anima::lipsync {

struct VoiceOptions {
  double frame_s = 0.01;
  double speech_above_floor_db = 15.0;  // speech: this much louder than the noise floor
  double hangover_s = 0.05;             // speech continues this long after the level drops
  double min_pause_s = 0.12;            // shorter quiet runs inside speech are speech
};

// One flag per frame: speech or not. The noise floor is the level that 10% of the frames stay
// under (so a file of continuous speech still has one), at least -70 dBFS.
std::vector<char> detect_voice(const Audio& audio, const VoiceOptions& options = {});

// The parts of a recording between its long pauses, where a recognizer may cut it and decode
// each part on its own: a pause is at least min_pause_s within above_floor_db of the noise floor
// (so soft speech, which is louder than that, is not cut out), and each part keeps margin_s of
// the pause beside its speech. Leading and trailing pauses count as pauses. One part, the whole
// audio, when there is no such pause, or no speech at all.
struct SplitOptions {
  double min_pause_s = 1.0;
  double margin_s = 0.25;
  double above_floor_db = 6.0;
};
struct AudioPart {
  double start_s = 0.0, end_s = 0.0;
};
std::vector<AudioPart> speech_parts(const Audio& audio, const SplitOptions& options = {});

// Shapes from loudness inside speech (quiet B, medium C, loud D; rest X outside), held for
// AnimationOptions::min_shape_s at least.
MouthTrack amplitude_track(const Audio& audio, const VoiceOptions& voice = {}, const AnimationOptions& animation = {});

}  // namespace anima::lipsync
