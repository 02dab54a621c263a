anima_add_module(mixer SOURCES playback.cpp pose_ops.cpp pose_ops_soa.cpp controller.cpp PUBLIC_DEPS anima::clip anima::runtime anima::compress)
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/tests/controller_test.cpp)
  anima_add_test(mixer_test SOURCES tests/pose_ops_test.cpp tests/controller_test.cpp
                 DEPS anima::mixer anima::offline anima::procedural)
  # Own binary: it replaces the global operator new to count allocations.
  anima_add_test(mixer_alloc_test SOURCES tests/no_alloc_test.cpp DEPS anima::mixer anima::offline anima::procedural)
endif()
