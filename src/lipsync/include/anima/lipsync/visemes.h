#pragma once
// Weighted visemes for rigs with Oculus (Meta) Lipsync's 15 viseme blend shapes (sil, PP, FF, TH,
// DD, kk, CH, SS, nn, RR, aa, E, ih, oh, ou): per frame, a weight for each, cross-fading between
// neighbouring phones so that the rig moves through them instead of snapping. Weights of a frame
// sum to 1.
#include <array>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "anima/lipsync/mouth.h"
#include "anima/lipsync/phones.h"

namespace anima::lipsync {

inline constexpr int kVisemeCount = 15;
enum class Viseme : unsigned char { kSil, kPP, kFF, kTH, kDD, kKK, kCH, kSS, kNN, kRR, kAA, kE, kIH, kOH, kOU };

std::string_view viseme_name(Viseme v);  // "sil", "PP", ..., "ou" (Oculus's names)
Viseme viseme_of(Phone phone);

struct VisemeTrack {
  double fps = 100.0;
  std::vector<std::array<float, kVisemeCount>> frames;  // frame i at time i / fps
};

struct VisemeOptions {
  double fps = 100.0;
  double blend_s = 0.06;  // each phone fades in over this across its start and out across its end
};

VisemeTrack visemes(std::span<const TimedPhone> phones, double duration_s, const VisemeOptions& options = {});
// From a mouth-shape track when there are no phones (the amplitude mode): A PP, B SS, C E, D aa,
// E oh, F ou, G FF, H nn, X sil.
VisemeTrack visemes(const MouthTrack& shapes, const VisemeOptions& options = {});

// {"fps": 100, "visemes": ["sil", ...], "frames": [[w0..w14], ...]} with 3 decimals.
std::string to_json(const VisemeTrack& track);

}  // namespace anima::lipsync
