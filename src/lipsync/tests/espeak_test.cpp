// espeak-ng as ground truth: the phones it reports are the ones in the sentence, every phoneme
// name it uses is mapped, and after the measured lead the stop closures are silent in the audio.
#include <gtest/gtest.h>

#include <cmath>
#include <set>

#include "anima/lipsync/burst.h"
#include "anima/lipsync/espeak.h"

namespace {

using namespace anima;
using namespace anima::lipsync;

double level_db(const Audio& a, double from, double to) {
  const auto i0 = std::size_t(std::max(0.0, from) * a.sample_rate), i1 = std::min(a.samples.size(), std::size_t(to * a.sample_rate));
  double e = 0.0;
  for (std::size_t i = i0; i < i1; ++i) e += double(a.samples[i]) * a.samples[i];
  return 10.0 * std::log10(e / double(std::max<std::size_t>(1, i1 - i0)) + 1e-12);
}

TEST(Espeak, SpeaksTheSentencesPhonesWithEveryNameMapped) {
  auto s = speak("Bob ate my apple pie.");
  ASSERT_TRUE(s.has_value()) << s.error().message();
  EXPECT_EQ(s->audio.sample_rate, 22050);
  EXPECT_GT(s->audio.duration_s(), 0.8);
  EXPECT_LT(s->audio.duration_s(), 2.0);
  std::string seq;
  for (const TimedPhone& p : s->phones)
    if (p.phone != Phone::kSilence) seq += std::string(phone_name(p.phone)) + " ";
  EXPECT_EQ(seq, "B AA B EY T M AY AE P AH L P AY ");
  for (std::size_t i = 1; i < s->phones.size(); ++i) EXPECT_GE(s->phones[i].start_s, s->phones[i - 1].end_s - 1e-9);
  EXPECT_FALSE(speak("hello", {"no-such-voice"}).has_value());
}

TEST(Espeak, LetterToSound) {
  auto str = [](const std::vector<Phone>& ps) {
    std::string s;
    for (Phone p : ps) s += std::string(phone_name(p)) + " ";
    return s;
  };
  EXPECT_EQ(str(pronounce("hello")), "HH AH L OW ");
  EXPECT_EQ(str(pronounce("blorptastic")).substr(0, 9), "B L AO R ");  // a made-up word still gets rules
  EXPECT_EQ(str(pronounce("bob ate")), "B AA B EY T ");
  EXPECT_TRUE(pronounce("").empty());
}

TEST(Espeak, EveryPhonemeOfSeveralVoicesIsKnown) {
  const char* text =
      "The quick brown fox jumps over the lazy dog. She sells sea shells by the shore. Would you like some hot tea or coffee? "
      "Measure the vision of treasure. Fire, hire, tour, pure, poor. Air, care, hair. Near here. Whether which what. "
      "Little bottle, butter, water. Button, kitten. Car, far, star. Bird, word, nurse. Cure, sure, during. Joyful boys. "
      "Fasten it after class, on the path at the top of the hill; let it sit, that is it.";
  for (const char* voice : {"en-us", "en-gb", "en-gb-scotland", "en-029", "en-gb-x-rp", "en-us+f3", "en+m3"}) {
    auto s = speak(text, {voice});
    ASSERT_TRUE(s.has_value()) << voice << ": " << s.error().message();
    std::set<std::string> unknown;
    for (const std::string& name : s->espeak_phonemes) {
      const auto ps = phones_of_espeak(name);
      if (name.empty() || name[0] == '_' || name == ";") continue;
      if (ps.size() == 1 && ps[0] == Phone::kSilence) unknown.insert(name);
    }
    EXPECT_TRUE(unknown.empty()) << voice << ": unmapped " << [&] { std::string u; for (const auto& n : unknown) u += "'" + n + "' "; return u; }();
  }
}

TEST(Espeak, StopClosuresAreWhereTheAudioIsSilent) {
  for (const char* voice : {"en-us", "en", "en-us+f3"}) {
    auto s = speak("Peter bought a big pot of potatoes, but Bob tipped it.", {voice});
    ASSERT_TRUE(s.has_value()) << voice << ": " << s.error().message();
    std::printf("%s: stop closures before espeak's events: median %.0f ms\n", voice, s->median_closure_s * 1000.0);
    EXPECT_GE(s->median_closure_s, 0.015) << voice;
    EXPECT_LE(s->median_closure_s, 0.08) << voice;
    // Each P, T or K before a vowel: its first 20 ms (inside the closure) at least 20 dB quieter
    // than the vowel (at espeak's own event times those 20 ms are the loud release).
    int checked = 0;
    for (std::size_t i = 0; i + 1 < s->phones.size(); ++i) {
      const TimedPhone& p = s->phones[i];
      const TimedPhone& v = s->phones[i + 1];
      if ((p.phone != Phone::kP && p.phone != Phone::kT && p.phone != Phone::kK) || !is_vowel(v.phone)) continue;
      const double closure = level_db(s->audio, p.start_s, p.start_s + 0.02);
      const double vowel = level_db(s->audio, v.start_s, v.end_s);
      EXPECT_LT(closure, vowel - 20.0) << voice << " " << phone_name(p.phone) << " at " << p.start_s << " (" << (i > 0 ? phone_name(s->phones[i - 1].phone) : "") << " before, " << phone_name(v.phone) << " after)";
      ++checked;
    }
    EXPECT_GE(checked, 5) << voice;
  }
}

}  // namespace

// The recognizer tells a voiceless stop's place from its burst (RecognizerOptions::
// place_from_bursts): in espeak's voices a P's burst centres under 2.3 kHz, a K's between 2.3
// and 3.3, a T's above.
TEST(Espeak, StopBurstsSitWhereTheirPlaceSays) {
  for (const char* voice : {"en-us", "en"}) {
    auto s = speak("A pie, a tie, a kite. Happy, hat, tack. Paper, taper, caper.", {voice});
    ASSERT_TRUE(s.has_value()) << s.error().message();
    int counted[3] = {0, 0, 0};
    for (const TimedPhone& p : s->phones) {
      const double hz = p.phone == Phone::kP || p.phone == Phone::kT || p.phone == Phone::kK ? burst_centroid_hz(s->audio, p.start_s, p.end_s) : 0.0;
      if (p.phone == Phone::kP) {
        EXPECT_LT(hz, 2300.0) << voice << " P at " << p.start_s;
        ++counted[0];
      } else if (p.phone == Phone::kK) {
        EXPECT_GT(hz, 2300.0) << voice << " K at " << p.start_s;
        EXPECT_LT(hz, 3300.0) << voice << " K at " << p.start_s;
        ++counted[1];
      } else if (p.phone == Phone::kT) {
        EXPECT_GT(hz, 3300.0) << voice << " T at " << p.start_s;
        ++counted[2];
      }
    }
    for (const int c : counted) EXPECT_GE(c, 3) << voice;
  }
}
