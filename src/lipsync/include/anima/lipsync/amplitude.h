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

// Shapes from loudness inside speech (quiet B, medium C, loud D; rest X outside), held for
// AnimationOptions::min_shape_s at least.
MouthTrack amplitude_track(const Audio& audio, const VoiceOptions& voice = {}, const AnimationOptions& animation = {});

}  // namespace anima::lipsync
