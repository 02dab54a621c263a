#pragma once
// A stop consonant's release burst: its spectrum tells where the mouth was closed (the lips give
// a low, diffuse burst; the velum a compact one in the middle; the teeth ridge a high one), which
// phone recognizers confuse most and a viewer sees most (closed lips or not).
#include "anima/lipsync/audio.h"

namespace anima::lipsync {

// The spectral centre of gravity, 500-8000 Hz, of the 15 ms after the sharpest rise in energy
// between start_s and 10 ms past end_s (a stop's closure then its release), both clamped to the
// audio. 0 when that stretch has no sound or the span is empty or not finite.
double burst_centroid_hz(const Audio& audio, double start_s, double end_s);

}  // namespace anima::lipsync
