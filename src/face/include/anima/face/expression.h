#pragma once
// What the channels ask of the face, as controls: emotions (FACS-style action units), the nine
// mouth shapes of lip-sync, and Oculus visemes for rigs without viseme targets.
#include "anima/face/rig.h"
#include "anima/lipsync/mouth.h"

namespace anima::face {

enum class Emotion : std::uint8_t { kNeutral, kSmile, kFrown, kAnger, kSurprise, kFear, kCount };
const char* emotion_name(Emotion e);  // "neutral", "smile", ...

// The controls of an emotion at full intensity, scaled by `intensity` in [0, 1].
Controls emotion_controls(Emotion e, float intensity = 1.0f);
// A mouth shape as speech controls (A: lips pressed; D: jaw wide open; F: lips round; ...).
Controls mouth_controls(lipsync::MouthShape shape);
// Weighted visemes as speech controls (for rigs that have no viseme targets).
Controls viseme_controls(const Visemes& visemes);

// The speech controls: the ones a speech channel drives.
bool is_speech_control(Control c);
bool is_blink_control(Control c);
bool is_gaze_control(Control c);

}  // namespace anima::face
