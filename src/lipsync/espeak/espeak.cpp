#include "anima/lipsync/espeak.h"

#include <espeak-ng/speak_lib.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <map>
#include <mutex>

namespace anima::lipsync {

namespace {

std::mutex g_espeak;
bool g_ready = false;
int g_rate = 0;

struct Collect {
  std::vector<short> samples;
  std::vector<std::pair<int, std::string>> events;  // ms, phoneme name
};
Collect* g_collect = nullptr;

int on_synth(short* wav, int n, espeak_EVENT* ev) {
  if (wav && n > 0) g_collect->samples.insert(g_collect->samples.end(), wav, wav + n);
  for (; ev && ev->type != espeakEVENT_LIST_TERMINATED; ++ev)
    if (ev->type == espeakEVENT_PHONEME) {
      char name[9] = {};
      std::memcpy(name, ev->id.string, 8);
      g_collect->events.push_back({ev->audio_position, name});
    }
  return 0;
}

}  // namespace

std::vector<Phone> phones_of_espeak(const std::string& name) {
  using P = Phone;
  static const std::map<std::string, std::vector<Phone>> kMap = {
      // vowels
      // "aa": the vowel of "path" and "fasten", ae in American, Scottish and Caribbean voices (RP's
      // is nearer AA).
      {"aa", {P::kAE}}, {"a", {P::kAE}}, {"a#", {P::kAH}}, {"A:", {P::kAA}}, {"A@", {P::kAA, P::kR}}, {"0", {P::kAA}}, {"O:", {P::kAO}}, {"O", {P::kAO}},
      {"O2", {P::kAO}}, {"O@", {P::kAO, P::kR}}, {"o@", {P::kAO, P::kR}}, {"V", {P::kAH}}, {"@", {P::kAH}}, {"@2", {P::kAH}}, {"@5", {P::kAH}},
      {"@L", {P::kAH, P::kL}}, {"3", {P::kER}}, {"3:", {P::kER}}, {"E", {P::kEH}}, {"e@", {P::kEH, P::kR}}, {"eI", {P::kEY}}, {"I", {P::kIH}},
      {"I2", {P::kIH}}, {"I#", {P::kIH}}, {"i", {P::kIY}}, {"i:", {P::kIY}}, {"i@", {P::kIY, P::kER}}, {"i@3", {P::kIY, P::kER}},
      {"I@", {P::kIH, P::kR}}, {"IR", {P::kIH, P::kR}}, {"VR", {P::kAH, P::kR}}, {"aI2", {P::kAY}}, {"U", {P::kUH}}, {"U@", {P::kUH, P::kR}}, {"u:", {P::kUW}}, {"aI", {P::kAY}}, {"aI@", {P::kAY, P::kER}},
      {"aI3", {P::kAY, P::kER}}, {"aU", {P::kAW}}, {"aU@", {P::kAW, P::kER}}, {"oU", {P::kOW}}, {"OI", {P::kOY}}, {"@U", {P::kOW}},
      // consonants
      {"p", {P::kP}}, {"b", {P::kB}}, {"t", {P::kT}}, {"t2", {P::kT}}, {"t[", {P::kT}},  // t[: a dental t (Caribbean)
      {"t#", {P::kD}},  // the flap of American "butter": voiced, no silent closure
       {"d", {P::kD}}, {"k", {P::kK}}, {"g", {P::kG}}, {"f", {P::kF}},
      {"v", {P::kV}}, {"T", {P::kTH}}, {"D", {P::kDH}}, {"s", {P::kS}}, {"z", {P::kZ}}, {"S", {P::kSH}}, {"Z", {P::kZH}}, {"tS", {P::kCH}},
      {"dZ", {P::kJH}}, {"h", {P::kHH}}, {"m", {P::kM}}, {"n", {P::kN}}, {"n-", {P::kN}}, {"N", {P::kNG}}, {"l", {P::kL}}, {"l/", {P::kL}},
      {"r", {P::kR}}, {"r-", {P::kR}}, {"w", {P::kW}}, {"w#", {P::kW}}, {"j", {P::kY}}, {"?", {P::kT}}, {"x", {P::kK}},
      // pauses
      {"_", {P::kSilence}}, {"_:", {P::kSilence}}, {"_!", {P::kSilence}}, {"_|", {P::kSilence}}};
  if (const auto it = kMap.find(name); it != kMap.end()) return it->second;
  if (name.empty() || name == ";" || name == "'" || name == ",") return {};  // markers without sound of their own
  return {P::kSilence};
}

namespace {
// Under g_espeak.
Status start_espeak() {
  if (g_ready) return ok();
  g_rate = espeak_Initialize(AUDIO_OUTPUT_SYNCHRONOUS, 0, nullptr, espeakINITIALIZE_PHONEME_EVENTS | espeakINITIALIZE_DONT_EXIT);
  if (g_rate <= 0) return make_error("espeak-ng could not start (is espeak-ng-data installed?)");
  espeak_SetSynthCallback(on_synth);
  g_ready = true;
  return ok();
}
}  // namespace

std::vector<Phone> pronounce(const std::string& text, const std::string& voice) {
  std::lock_guard lock(g_espeak);
  if (!start_espeak() || espeak_SetVoiceByName(voice.c_str()) != EE_OK) return {};
  std::vector<Phone> out;
  const void* at = text.c_str();
  // One clause per call; names separated by '|' (stress marks ' and , come inside them).
  while (at) {
    const char* ph = espeak_TextToPhonemes(&at, espeakCHARS_UTF8, int('|') << 8);
    if (!ph) break;
    std::string name;
    auto flush = [&] {
      std::string clean;
      for (char c : name)
        if (c != '\'' && c != ',' && c != ' ') clean += c;
      for (Phone p : phones_of_espeak(clean))
        if (p != Phone::kSilence) out.push_back(p);
      name.clear();
    };
    for (const char* c = ph; *c; ++c) {
      if (*c == '|' || *c == ' ') flush();
      else name += *c;
    }
    flush();
  }
  return out;
}

Result<Spoken> speak(const std::string& text, const SpeakOptions& options) {
  std::lock_guard lock(g_espeak);
  ANIMA_CHECK(start_espeak());
  if (espeak_SetVoiceByName(options.voice.c_str()) != EE_OK) {
    // Not a voice file name ("en-gb" is the file "gmw/en"): the voice whose languages list it.
    const std::size_t plus = options.voice.find('+');
    const std::string language = options.voice.substr(0, plus), variant = plus == std::string::npos ? "" : options.voice.substr(plus);
    std::string file;
    for (const espeak_VOICE** v = espeak_ListVoices(nullptr); v && *v && file.empty(); ++v)
      for (const char* l = (*v)->languages; l && *l; l += std::strlen(l + 1) + 2)  // priority byte, name, NUL
        if (language == l + 1 && (*v)->identifier) file = (*v)->identifier;
    if (file.empty() || espeak_SetVoiceByName((file + variant).c_str()) != EE_OK) return make_error("espeak-ng has no voice '" + options.voice + "'");
  }
  espeak_SetParameter(espeakRATE, options.words_per_minute, 0);
  espeak_SetParameter(espeakPITCH, options.pitch, 0);
  Collect collect;
  g_collect = &collect;
  const espeak_ERROR e = espeak_Synth(text.c_str(), text.size() + 1, 0, POS_CHARACTER, 0, espeakCHARS_UTF8, nullptr, nullptr);
  espeak_Synchronize();
  g_collect = nullptr;
  if (e != EE_OK) return make_error("espeak-ng could not speak the text");

  Spoken out;
  out.audio.sample_rate = g_rate;
  out.audio.samples.reserve(collect.samples.size());
  for (short s : collect.samples) out.audio.samples.push_back(float(s) / 32768.0f);
  const double duration = out.audio.duration_s();
  // Each event runs until the next; multi-phone events share their span (the first part a little
  // longer: "e@" is mostly its vowel).
  for (std::size_t i = 0; i < collect.events.size(); ++i) {
    out.espeak_phonemes.push_back(collect.events[i].second);
    const double a = collect.events[i].first / 1000.0;
    const double b = i + 1 < collect.events.size() ? collect.events[i + 1].first / 1000.0 : duration;
    const std::vector<Phone> ps = phones_of_espeak(collect.events[i].second);
    if (ps.empty() || !(b > a)) continue;
    const double first = ps.size() == 1 ? 1.0 : 0.6;
    double at = a;
    for (std::size_t k = 0; k < ps.size(); ++k) {
      const double len = (b - a) * (k == 0 ? first : (1.0 - first) / double(ps.size() - 1));
      out.phones.push_back({ps[k], at, std::min(duration, at + len)});
      at += len;
    }
  }
  align_closures(out);
  return out;
}

namespace {
bool is_stop(Phone p) { return p == Phone::kP || p == Phone::kB || p == Phone::kT || p == Phone::kD || p == Phone::kK || p == Phone::kG; }
bool is_voiceless_stop(Phone p) { return p == Phone::kP || p == Phone::kT || p == Phone::kK; }
}  // namespace

double align_closures(Spoken& spoken) {
  const Audio& a = spoken.audio;
  const int frame = std::max(1, a.sample_rate / 1000);  // 1 ms
  const std::size_t n = a.samples.size() / std::size_t(frame);
  if (n < 20 || spoken.phones.empty()) return 0.0;
  std::vector<double> db(n);
  for (std::size_t i = 0; i < n; ++i) {
    double e = 0.0;
    for (int k = 0; k < frame; ++k) {
      const double v = a.samples[i * std::size_t(frame) + std::size_t(k)];
      e += v * v;
    }
    db[i] = 10.0 * std::log10(e / frame + 1e-12);
  }
  std::vector<double> sorted = db;
  std::sort(sorted.begin(), sorted.end());
  const double loud = sorted[sorted.size() * 9 / 10];
  // A closure: the run of frames right before the event quieter than speech by 20 dB (voiceless
  // stops: silence or breath) or 15 dB (voiced: a voice bar under the shut mouth).
  auto closure_before = [&](double t, double below) {
    const std::size_t at = std::min(n, std::size_t(std::lround(t * 1000.0)));
    std::size_t from = at;
    while (from > 0 && at - from < 120 && db[from - 1] < loud - below) --from;
    return double(at - from) / 1000.0;
  };
  std::vector<double> measured;
  for (std::size_t i = 0; i < spoken.phones.size(); ++i) {
    TimedPhone& p = spoken.phones[i];
    if (!is_stop(p.phone)) continue;
    const bool voiceless = is_voiceless_stop(p.phone);
    const double closure = closure_before(p.start_s, voiceless ? 20.0 : 15.0);
    if (voiceless && closure > 0.0) measured.push_back(closure);
    const double room = i > 0 ? std::max(0.0, spoken.phones[i - 1].end_s - spoken.phones[i - 1].start_s - 0.01) : p.start_s;
    const double back = std::min(closure, room);
    p.start_s -= back;
    if (i > 0) spoken.phones[i - 1].end_s = p.start_s;
  }
  double median = 0.0;
  if (!measured.empty()) {
    std::nth_element(measured.begin(), measured.begin() + std::ptrdiff_t(measured.size() / 2), measured.end());
    median = measured[measured.size() / 2];
  }
  spoken.median_closure_s = median;
  return median;
}

}  // namespace anima::lipsync
