#pragma once
// Audio samples as lip-sync works on them: mono float at a sample rate. Reading, writing and
// resampling files (libsndfile, libsamplerate) are in audio_io.h, target anima::lipsync_audio,
// so that code using only the samples needs no audio library.
#include <vector>

namespace anima::lipsync {

struct Audio {
  int sample_rate = 0;         // Hz
  std::vector<float> samples;  // mono, full scale +-1
  double duration_s() const { return sample_rate > 0 ? double(samples.size()) / sample_rate : 0.0; }
};

}  // namespace anima::lipsync
