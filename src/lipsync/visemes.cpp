#include "anima/lipsync/visemes.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace anima::lipsync {

namespace {
constexpr std::array<std::string_view, kVisemeCount> kNames = {"sil", "PP", "FF", "TH", "DD", "kk", "CH", "SS", "nn", "RR", "aa", "E", "ih", "oh", "ou"};
}

std::string_view viseme_name(Viseme v) { return kNames[static_cast<std::size_t>(v)]; }

Viseme viseme_of(Phone phone) {
  using P = Phone;
  switch (phone) {
    case P::kP: case P::kB: case P::kM: return Viseme::kPP;
    case P::kF: case P::kV: return Viseme::kFF;
    case P::kTH: case P::kDH: return Viseme::kTH;
    case P::kT: case P::kD: return Viseme::kDD;
    case P::kK: case P::kG: case P::kNG: case P::kHH: return Viseme::kKK;
    case P::kCH: case P::kJH: case P::kSH: case P::kZH: return Viseme::kCH;
    case P::kS: case P::kZ: return Viseme::kSS;
    case P::kN: case P::kL: return Viseme::kNN;
    case P::kR: case P::kER: return Viseme::kRR;
    case P::kAA: case P::kAE: case P::kAH: case P::kAY: case P::kAW: return Viseme::kAA;
    case P::kEH: case P::kEY: return Viseme::kE;
    case P::kIH: case P::kIY: case P::kY: return Viseme::kIH;
    case P::kAO: case P::kOW: case P::kOY: return Viseme::kOH;
    case P::kUH: case P::kUW: case P::kW: return Viseme::kOU;
    default: return Viseme::kSil;
  }
}

namespace {
struct Span {
  double start, end;
  Viseme viseme;
};

VisemeTrack blend(const std::vector<Span>& spans, double duration_s, const VisemeOptions& o) {
  VisemeTrack out;
  out.fps = o.fps > 0.0 ? o.fps : 100.0;
  const std::size_t n = std::size_t(std::max(0.0, std::floor(duration_s * out.fps))) + 1;
  out.frames.assign(n, {});
  const double half = 0.5 * std::max(o.blend_s, 1e-6);
  for (std::size_t f = 0; f < n; ++f) {
    const double t = double(f) / out.fps;
    auto& w = out.frames[f];
    // Each phone's weight: 1 inside it, ramping linearly over +-half around its ends (so two
    // neighbours cross at their shared boundary at 0.5 each); silence where no phone reaches.
    float total = 0.0f;
    for (const Span& p : spans) {
      if (t < p.start - half || t > p.end + half) continue;
      const double rise = std::clamp((t - (p.start - half)) / (2.0 * half), 0.0, 1.0);
      const double fall = std::clamp(((p.end + half) - t) / (2.0 * half), 0.0, 1.0);
      const float v = float(std::min(rise, fall));
      w[std::size_t(p.viseme)] += v;
      total += v;
    }
    if (total < 1.0f) {
      w[0] += 1.0f - total;
      total = 1.0f;
    }
    for (float& x : w) x /= total;
  }
  return out;
}
}  // namespace

VisemeTrack visemes(std::span<const TimedPhone> phones, double duration_s, const VisemeOptions& o) {
  std::vector<Span> spans;
  for (const TimedPhone& p : phones) spans.push_back({p.start_s, p.end_s, viseme_of(p.phone)});
  return blend(spans, duration_s, o);
}

VisemeTrack visemes(const MouthTrack& shapes, const VisemeOptions& o) {
  constexpr Viseme kOf[kMouthShapeCount] = {Viseme::kPP, Viseme::kSS, Viseme::kE,  Viseme::kAA, Viseme::kOH,
                                            Viseme::kOU, Viseme::kFF, Viseme::kNN, Viseme::kSil};
  std::vector<Span> spans;
  for (const MouthCue& c : shapes.cues) spans.push_back({c.start_s, c.end_s, kOf[static_cast<int>(c.shape)]});
  return blend(spans, shapes.duration_s, o);
}

std::string to_json(const VisemeTrack& track) {
  std::string s = "{\n  \"fps\": " + std::to_string(int(std::lround(track.fps))) + ",\n  \"visemes\": [";
  for (int i = 0; i < kVisemeCount; ++i) s += std::string(i ? ", " : "") + "\"" + std::string(kNames[std::size_t(i)]) + "\"";
  s += "],\n  \"frames\": [\n";
  char b[16];
  for (std::size_t f = 0; f < track.frames.size(); ++f) {
    s += "    [";
    for (int i = 0; i < kVisemeCount; ++i) {
      std::snprintf(b, sizeof b, "%s%.3f", i ? "," : "", double(track.frames[f][std::size_t(i)]));
      s += b;
    }
    s += f + 1 < track.frames.size() ? "],\n" : "]\n";
  }
  s += "  ]\n}\n";
  return s;
}

}  // namespace anima::lipsync
