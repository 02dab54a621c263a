#pragma once
// Phones (ARPAbet, as CMUdict and pocketsphinx's en-us model spell them) and the rules that turn
// a timed phone sequence into mouth shapes: each phone's target shape, then what animators do
// to make it read as speech: closed lips on P/B/M always shown, vowels anticipated, shapes held
// long enough to see, tweens between far-apart shapes, back consonants coloured by their vowels,
// short pauses without a full close.
#include <optional>
#include <span>
#include <string_view>
#include <vector>

#include "anima/lipsync/mouth.h"

namespace anima::lipsync {

enum class Phone : unsigned char {
  kAA, kAE, kAH, kAO, kAW, kAY, kEH, kER, kEY, kIH, kIY, kOW, kOY, kUH, kUW,  // vowels
  kB, kCH, kD, kDH, kF, kG, kHH, kJH, kK, kL, kM, kN, kNG, kP, kR, kS, kSH, kT, kTH, kV, kW, kY, kZ, kZH,
  kSilence,
  kCount
};

std::string_view phone_name(Phone phone);  // "AA" .. "ZH", "SIL"
// ARPAbet names in any case, with or without a stress digit ("ah0", "AH1"); "SIL", "sil", "+NSN+"
// style fillers and "" are silence. Unknown names: nullopt.
std::optional<Phone> phone_from_name(std::string_view name);
bool is_vowel(Phone phone);

struct TimedPhone {
  Phone phone = Phone::kSilence;
  double start_s = 0.0, end_s = 0.0;
};

// The shape a phone aims at (diphthongs: where they start; see glide_shape).
MouthShape target_shape(Phone phone);
// Where a diphthong (AW, AY, EY, OW, OY) ends up, nullopt for the others.
std::optional<MouthShape> glide_shape(Phone phone);

struct AnimationOptions {
  double min_shape_s = 0.06;      // shorter shapes (but closed lips) merge into a neighbour
  double min_closed_s = 0.05;     // P/B/M show closed lips at least this long, centred on the phone
  double anticipation_s = 0.04;   // vowels start forming this much before they sound
  double tween_s = 0.04;          // an in-between shape between wide open and closed
  double short_pause_s = 0.15;    // pauses inside speech shorter than this keep the mouth at B
};

// The mouth-shape track over [0, duration_s] for phones in time order (gaps are silence).
MouthTrack animate(std::span<const TimedPhone> phones, double duration_s, const AnimationOptions& options = {});

}  // namespace anima::lipsync
