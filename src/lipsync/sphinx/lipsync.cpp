#include "anima/lipsync/lipsync.h"

namespace anima::lipsync {

const char* method_name(Method method) {
  switch (method) {
    case Method::kAuto: return "auto";
    case Method::kAligned: return "aligned";
    case Method::kRecognized: return "recognized";
    case Method::kAmplitude: return "amplitude";
  }
  return "?";
}

Result<LipsyncResult> lipsync(const Audio& audio, const LipsyncSettings& s) {
  LipsyncResult out;
  Method method = s.method;
  if (method == Method::kAligned && s.dialog.empty()) return make_error("aligned lip-sync needs the dialog (the transcript)");
  if (method == Method::kAuto) method = s.dialog.empty() ? Method::kRecognized : Method::kAligned;
  out.method = method;
  if (method == Method::kAmplitude) {
    out.track = amplitude_track(audio, {}, s.animation);
    if (s.progress) s.progress(1.0);
    return out;
  }
  auto recognizer = Recognizer::create(s.recognizer);
  if (!recognizer) {
    if (s.method != Method::kAuto) return recognizer.error();
    out.method = Method::kAmplitude;
    out.note = recognizer.error().message() + ": using the amplitude mode";
    out.track = amplitude_track(audio, {}, s.animation);
    if (s.progress) s.progress(1.0);
    return out;
  }
  if (method == Method::kAligned) {
    auto aligned = recognizer->align(audio, s.dialog, &out.guessed_words, s.progress);
    if (!aligned && s.method != Method::kAuto) return aligned.error();
    if (aligned) {
      out.phones = std::move(*aligned);
    } else {  // auto: a dialog that cannot be aligned still gets a track
      out.method = Method::kRecognized;
      out.note = aligned.error().message() + ": recognizing without it";
      out.guessed_words.clear();
      ANIMA_TRY(out.phones, recognizer->recognize(audio, s.progress));
    }
  } else {
    ANIMA_TRY(out.phones, recognizer->recognize(audio, s.progress));
  }
  out.track = animate(out.phones, audio.duration_s(), s.animation);
  return out;
}

}  // namespace anima::lipsync
