# Lip-sync: mouth-shape tracks (Rhubarb's formats), the phone-to-shape animation rules, visemes,
# the amplitude fallback, stops' release bursts and the accuracy scoring, on samples in memory: no audio library (the
# face rig uses it). Audio files are lipsync_audio's.
anima_add_module(lipsync SOURCES mouth.cpp phones.cpp score.cpp amplitude.cpp visemes.cpp burst.cpp
  PUBLIC_DEPS anima::core
  PRIVATE_DEPS nlohmann_json::nlohmann_json)
anima_add_test(lipsync_test SOURCES tests/mouth_test.cpp tests/phones_test.cpp tests/score_test.cpp tests/visemes_test.cpp tests/burst_test.cpp
  DEPS anima::lipsync nlohmann_json::nlohmann_json)

# Audio files: reading (libsndfile), writing, resampling (libsamplerate).
find_package(PkgConfig REQUIRED)
pkg_check_modules(SNDFILE REQUIRED IMPORTED_TARGET sndfile)
pkg_check_modules(SAMPLERATE REQUIRED IMPORTED_TARGET samplerate)
anima_add_module(lipsync_audio SOURCES audio.cpp PUBLIC_DEPS anima::lipsync PRIVATE_DEPS PkgConfig::SNDFILE PkgConfig::SAMPLERATE)
anima_add_test(lipsync_audio_test SOURCES tests/audio_test.cpp DEPS anima::lipsync_audio)

# Synthetic speech with phone timings (espeak-ng), for the tests and the accuracy benchmark.
find_library(ESPEAK_NG_LIBRARY espeak-ng REQUIRED)
anima_add_module(lipsync_espeak SOURCES espeak/espeak.cpp PUBLIC_DEPS anima::lipsync PRIVATE_DEPS ${ESPEAK_NG_LIBRARY})
anima_add_test(lipsync_espeak_test SOURCES tests/espeak_test.cpp tests/amplitude_test.cpp DEPS anima::lipsync_espeak)

# Recognition and alignment on pocketsphinx. Its pkg-config file names /usr/include/sphinxbase,
# which Debian does not ship: the include dirs are found by hand.
find_path(POCKETSPHINX_INCLUDE_DIR pocketsphinx.h PATH_SUFFIXES pocketsphinx REQUIRED)
find_path(SPHINXBASE_INCLUDE_DIR sphinxbase/fsg_model.h PATHS /usr/include/x86_64-linux-gnu REQUIRED)
find_library(POCKETSPHINX_LIBRARY pocketsphinx REQUIRED)
find_library(SPHINXBASE_LIBRARY sphinxbase REQUIRED)
anima_add_module(lipsync_sphinx SOURCES sphinx/recognizer.cpp sphinx/adapt.cpp sphinx/lipsync.cpp PUBLIC_DEPS anima::lipsync_audio PRIVATE_DEPS anima::lipsync_espeak ${POCKETSPHINX_LIBRARY} ${SPHINXBASE_LIBRARY})
target_include_directories(anima_lipsync_sphinx SYSTEM PRIVATE ${POCKETSPHINX_INCLUDE_DIR} ${SPHINXBASE_INCLUDE_DIR} ${SPHINXBASE_INCLUDE_DIR}/sphinxbase)
anima_add_test(lipsync_sphinx_test SOURCES tests/recognizer_test.cpp tests/adapt_test.cpp DEPS anima::lipsync_sphinx anima::lipsync_espeak)
