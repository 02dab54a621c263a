# offline: what a game builds before it ships, from raw clips: error-bounded compressed clips and
# packed clips (their samplers are the compress module's), the error metric, binding clips to
# another skeleton by joint names, changing an asset's length unit, mirroring clips left for right.
anima_add_module(offline SOURCES compress_clip.cpp pack_clip.cpp error_metric.cpp bind_clip.cpp units.cpp mirror_clip.cpp
                 PUBLIC_DEPS anima::clip anima::compress anima::runtime anima::skin)
anima_add_test(offline_test SOURCES tests/units_test.cpp tests/mirror_clip_test.cpp DEPS anima::offline anima::procedural)
