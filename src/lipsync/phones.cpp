#include "anima/lipsync/phones.h"

#include <algorithm>
#include <array>
#include <cctype>
#include <string>

namespace anima::lipsync {

namespace {

constexpr std::array<std::string_view, static_cast<std::size_t>(Phone::kCount)> kNames = {
    "AA", "AE", "AH", "AO", "AW", "AY", "EH", "ER", "EY", "IH", "IY", "OW", "OY", "UH", "UW",
    "B",  "CH", "D",  "DH", "F",  "G",  "HH", "JH", "K",  "L",  "M",  "N",  "NG", "P",  "R",
    "S",  "SH", "T",  "TH", "V",  "W",  "Y",  "Z",  "ZH", "SIL"};

using S = MouthShape;

// One shape over a span, and whether it is a P/B/M closure (never merged away).
struct Segment {
  double start, end;
  MouthShape shape;
  bool closure = false;
  bool vowel = false;
  double length() const { return end - start; }
};

bool open_shape(MouthShape s) { return s == S::kC || s == S::kD; }

}  // namespace

std::string_view phone_name(Phone phone) { return kNames[static_cast<std::size_t>(phone)]; }

std::optional<Phone> phone_from_name(std::string_view name) {
  std::string upper;
  for (char c : name)
    if (!std::isdigit(static_cast<unsigned char>(c))) upper += char(std::toupper(static_cast<unsigned char>(c)));
  if (upper.empty() || upper == "SIL" || (upper.size() > 2 && upper.front() == '+' && upper.back() == '+') || upper == "<S>" || upper == "</S>")
    return Phone::kSilence;
  for (std::size_t i = 0; i < kNames.size(); ++i)
    if (kNames[i] == upper) return static_cast<Phone>(i);
  return std::nullopt;
}

bool is_vowel(Phone phone) { return phone <= Phone::kUW; }

MouthShape target_shape(Phone phone) {
  switch (phone) {
    case Phone::kAA: case Phone::kAW: case Phone::kAY: return S::kD;
    case Phone::kAE: case Phone::kAH: case Phone::kEH: case Phone::kEY: return S::kC;
    case Phone::kAO: case Phone::kER: case Phone::kOW: case Phone::kOY: return S::kE;
    case Phone::kIH: case Phone::kIY: return S::kB;
    case Phone::kUH: case Phone::kUW: case Phone::kW: return S::kF;
    case Phone::kB: case Phone::kM: case Phone::kP: return S::kA;
    case Phone::kF: case Phone::kV: return S::kG;
    case Phone::kL: return S::kH;
    case Phone::kR: return S::kE;
    case Phone::kSilence: case Phone::kCount: return S::kX;
    default: return S::kB;  // the other consonants: teeth together, lips apart
  }
}

std::optional<MouthShape> glide_shape(Phone phone) {
  switch (phone) {
    case Phone::kAW: case Phone::kOW: return S::kF;
    case Phone::kAY: case Phone::kEY: case Phone::kOY: return S::kB;
    default: return std::nullopt;
  }
}

MouthTrack animate(std::span<const TimedPhone> phones, double duration_s, const AnimationOptions& o) {
  const double duration = std::max(0.0, duration_s);
  // 1. Each phone's shapes; back consonants and H take their colour from the vowels around them,
  //    short pauses inside speech stay slightly open.
  std::vector<TimedPhone> in;
  for (const TimedPhone& p : phones) {
    const double a = std::clamp(p.start_s, 0.0, duration), b = std::clamp(p.end_s, 0.0, duration);
    const double from = in.empty() ? 0.0 : in.back().end_s;
    if (b <= std::max(a, from)) continue;
    in.push_back({p.phone, std::max(a, from), b});
  }
  auto vowel_shape_at = [&](std::size_t i) -> std::optional<MouthShape> {
    if (i < in.size() && is_vowel(in[i].phone)) return target_shape(in[i].phone);
    return std::nullopt;
  };
  std::vector<Segment> seg;
  double at = 0.0;
  for (std::size_t i = 0; i < in.size(); ++i) {
    const TimedPhone& p = in[i];
    if (p.start_s > at) seg.push_back({at, p.start_s, S::kX});
    MouthShape shape = target_shape(p.phone);
    const auto prev = i > 0 ? vowel_shape_at(i - 1) : std::nullopt;
    const auto next = vowel_shape_at(i + 1);
    switch (p.phone) {
      case Phone::kHH: shape = next ? *next : S::kB; break;  // breathed into the coming vowel
      case Phone::kK: case Phone::kG: case Phone::kNG:
        shape = prev && next && open_shape(*prev) && open_shape(*next) ? S::kC : S::kB;  // the jaw stays open between open vowels
        break;
      default: break;
    }
    if (p.phone == Phone::kSilence) {
      const bool inside = i > 0 && i + 1 < in.size();
      shape = inside && p.end_s - p.start_s < o.short_pause_s ? S::kB : S::kX;
    }
    const auto glide = glide_shape(p.phone);
    const bool closure = target_shape(p.phone) == S::kA;
    if (glide) {
      const double split = p.start_s + 0.6 * (p.end_s - p.start_s);
      seg.push_back({p.start_s, split, shape, false, true});
      seg.push_back({split, p.end_s, *glide, false, true});
    } else {
      seg.push_back({p.start_s, p.end_s, shape, closure, is_vowel(p.phone)});
    }
    at = p.end_s;
  }
  if (at < duration) seg.push_back({at, duration, S::kX});

  // 2. Anticipation: a vowel's shape forms before it sounds, taking up to half of what precedes
  //    it (not a closure's time: those must be seen).
  for (std::size_t i = 1; i < seg.size(); ++i) {
    if (!seg[i].vowel || seg[i - 1].vowel || seg[i - 1].closure) continue;
    const double take = std::min(o.anticipation_s, 0.5 * seg[i - 1].length());
    seg[i - 1].end -= take;
    seg[i].start -= take;
  }

  // 3. Closed lips long enough to see, centred on the P/B/M, taken from the neighbours.
  for (std::size_t i = 0; i < seg.size(); ++i) {
    if (!seg[i].closure || seg[i].length() >= o.min_closed_s) continue;
    const double centre = 0.5 * (seg[i].start + seg[i].end);
    double a = std::max(centre - 0.5 * o.min_closed_s, 0.0), b = std::min(centre + 0.5 * o.min_closed_s, duration);
    if (i > 0) a = std::max(a, seg[i - 1].start + 0.25 * seg[i - 1].length());
    if (i + 1 < seg.size()) b = std::min(b, seg[i + 1].end - 0.25 * seg[i + 1].length());
    if (i > 0) seg[i - 1].end = a;
    if (i + 1 < seg.size()) seg[i + 1].start = b;
    seg[i].start = a;
    seg[i].end = b;
  }

  // 4. Merge equal neighbours; then fold shapes too short to read into their longer neighbour
  //    (closures stay), shortest first.
  auto merge_equal = [&] {
    std::vector<Segment> out;
    for (const Segment& s : seg) {
      if (!(s.end > s.start)) continue;
      if (!out.empty() && out.back().shape == s.shape) {
        out.back().end = s.end;
        out.back().closure |= s.closure;
        out.back().vowel |= s.vowel;
      } else {
        out.push_back(s);
      }
    }
    seg = std::move(out);
  };
  merge_equal();
  for (;;) {
    std::size_t shortest = seg.size();
    for (std::size_t i = 0; i < seg.size(); ++i)
      if (!seg[i].closure && seg[i].length() < o.min_shape_s && seg.size() > 1 &&
          (shortest == seg.size() || seg[i].length() < seg[shortest].length()))
        shortest = i;
    if (shortest == seg.size()) break;
    const std::size_t i = shortest;
    const bool left = i > 0 && (i + 1 >= seg.size() || seg[i - 1].length() >= seg[i + 1].length());
    if (left) seg[i - 1].end = seg[i].end;
    else seg[i + 1].start = seg[i].start;
    seg.erase(seg.begin() + std::ptrdiff_t(i));
    merge_equal();
  }

  // 5. Tweens: wide open and closed are too far apart to cut between; show C on the way,
  //    taken from the open side.
  std::vector<Segment> tweened;
  for (std::size_t i = 0; i < seg.size(); ++i) {
    Segment s = seg[i];
    auto closed = [](MouthShape m) { return m == S::kA || m == S::kX; };
    const bool from_closed = i > 0 && closed(seg[i - 1].shape);
    const bool to_closed = i + 1 < seg.size() && closed(seg[i + 1].shape);
    if (s.shape == S::kD && from_closed && s.length() >= o.tween_s + o.min_shape_s) {
      tweened.push_back({s.start, s.start + o.tween_s, S::kC});
      s.start += o.tween_s;
    }
    const bool tail = s.shape == S::kD && to_closed && s.length() >= o.tween_s + o.min_shape_s;
    if (tail) s.end -= o.tween_s;
    tweened.push_back(s);
    if (tail) tweened.push_back({s.end, s.end + o.tween_s, S::kC});
  }

  MouthTrack track;
  track.duration_s = duration;
  for (const Segment& s : tweened) track.cues.push_back({s.start, s.end, s.shape});
  return normalized(std::move(track));
}

}  // namespace anima::lipsync
