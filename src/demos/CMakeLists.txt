# demos: the built-in demos of anima (walk/run, IK on uneven ground, a ragdoll, a speaking face,
# the stick-driven Character in a level),
# rendered headless to MP4 and a contact sheet. They show the modules working together; the
# renderer knows nothing of them. Used by tools/anima.
anima_add_module(demos
  SOURCES locomotion.cpp ik.cpp ragdoll.cpp face.cpp character.cpp frames.cpp
  PUBLIC_DEPS anima::skin anima::face anima::lipsync anima::character
  PRIVATE_DEPS anima::render anima::image anima::mixer anima::ik anima::physics_bullet anima::character_bullet anima::character_procedural anima::procedural)
anima_add_test(demos_locomotion_test SOURCES tests/locomotion_test.cpp DEPS anima::demos anima::render)
if(TARGET demos_locomotion_test)
  target_include_directories(demos_locomotion_test PRIVATE ${CMAKE_SOURCE_DIR}/src/render/tests)  # test_figure.h
endif()
anima_add_test(demos_character_test SOURCES tests/character_test.cpp DEPS anima::demos anima::render anima::image anima::procedural)
