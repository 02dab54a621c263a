# Lip-sync: speech audio in (libsndfile, libsamplerate), mouth-shape tracks out (Rhubarb's
# formats), the phone-to-shape animation rules and the accuracy scoring. Not part of the runtime
# core: nothing there depends on audio.
find_package(PkgConfig REQUIRED)
pkg_check_modules(SNDFILE REQUIRED IMPORTED_TARGET sndfile)
pkg_check_modules(SAMPLERATE REQUIRED IMPORTED_TARGET samplerate)
anima_add_module(lipsync SOURCES audio.cpp mouth.cpp phones.cpp score.cpp amplitude.cpp
  PUBLIC_DEPS anima::core
  PRIVATE_DEPS PkgConfig::SNDFILE PkgConfig::SAMPLERATE nlohmann_json::nlohmann_json)
anima_add_test(lipsync_test SOURCES tests/audio_test.cpp tests/mouth_test.cpp tests/phones_test.cpp tests/score_test.cpp
  DEPS anima::lipsync PkgConfig::SNDFILE)

# Synthetic speech with phone timings (espeak-ng), for the tests and the accuracy benchmark.
find_library(ESPEAK_NG_LIBRARY espeak-ng REQUIRED)
anima_add_module(lipsync_espeak SOURCES espeak/espeak.cpp PUBLIC_DEPS anima::lipsync PRIVATE_DEPS ${ESPEAK_NG_LIBRARY})
anima_add_test(lipsync_espeak_test SOURCES tests/espeak_test.cpp tests/amplitude_test.cpp DEPS anima::lipsync_espeak)
