# anima's examples: small programs a game programmer reads first, one part each. Built in the
# source tree (and run by the tests), or on their own against an installed anima:
#   cmake -S examples -B build-examples -DCMAKE_PREFIX_PATH=/where/anima/is/installed
cmake_minimum_required(VERSION 3.25)
if(NOT TARGET anima::runtime)  # on their own: find the installed package
  project(anima_examples LANGUAGES CXX)
  set(CMAKE_CXX_STANDARD 20)
  set(CMAKE_CXX_STANDARD_REQUIRED ON)
  find_package(anima CONFIG REQUIRED COMPONENTS runtime mixer graph character character_procedural format offline procedural ik retarget)
  set(anima_examples_standalone ON)
else()
  set(anima_WITH_BULLET ${ANIMA_WITH_BULLET})
  set(anima_WITH_LIPSYNC ${ANIMA_WITH_LIPSYNC})
endif()

# Loads an .anima file and plays it with skinning: runtime modules only.
add_executable(anima_example_play_anima play_anima.cpp)
target_link_libraries(anima_example_play_anima PRIVATE anima::format anima::mixer anima::runtime)
# Writes the procedural humanoid as the .anima file the player loads.
add_executable(anima_example_make_sample_anima make_sample_anima.cpp)
target_link_libraries(anima_example_make_sample_anima PRIVATE anima::format anima::offline anima::procedural)
# Walk and run blended by speed, an upper-body layer under a mask.
add_executable(anima_example_blend_layers blend_layers.cpp)
target_link_libraries(anima_example_blend_layers PRIVATE anima::mixer anima::procedural)
# Foot placement on uneven ground and a look-at.
add_executable(anima_example_ik_feet_look_at ik_feet_look_at.cpp)
target_link_libraries(anima_example_ik_feet_look_at PRIVATE anima::ik anima::procedural)
# An animation graph: idle, a walk/run blend space, a jump; the stick drives it.
add_executable(anima_example_animation_graph animation_graph.cpp)
target_link_libraries(anima_example_animation_graph PRIVATE anima::graph anima::offline anima::procedural)
# A character driven by a stick over the built-in course, with what a player would notice.
add_executable(anima_example_character_locomotion character_locomotion.cpp)
target_link_libraries(anima_example_character_locomotion PRIVATE anima::character anima::character_procedural)
# A run retargeted onto a smaller humanoid with other joint names.
add_executable(anima_example_retarget_clip retarget_clip.cpp)
target_link_libraries(anima_example_retarget_clip PRIVATE anima::retarget anima::procedural)
set(anima_examples anima_example_play_anima anima_example_make_sample_anima anima_example_blend_layers
    anima_example_ik_feet_look_at anima_example_animation_graph anima_example_character_locomotion anima_example_retarget_clip)
if(anima_WITH_BULLET)  # a ragdoll on Bullet
  add_executable(anima_example_ragdoll ragdoll.cpp)
  target_link_libraries(anima_example_ragdoll PRIVATE anima::physics_bullet anima::physics anima::procedural)
  list(APPEND anima_examples anima_example_ragdoll)
endif()
if(anima_WITH_LIPSYNC)  # lip-sync driving a face
  add_executable(anima_example_lipsync_face lipsync_face.cpp)
  target_link_libraries(anima_example_lipsync_face PRIVATE anima::face anima::lipsync_sphinx anima::lipsync_espeak anima::procedural)
  list(APPEND anima_examples anima_example_lipsync_face)
endif()
if(anima_examples_standalone)
  return()
endif()

foreach(e ${anima_examples})
  target_link_libraries(${e} PRIVATE anima_warnings)
endforeach()
if(NOT ANIMA_BUILD_TESTS)
  return()
endif()

# Each example runs and checks its own result (exit 1 when it looks wrong).
set(sample ${CMAKE_CURRENT_BINARY_DIR}/sample.anima)
add_test(NAME Examples.MakeSampleAnima COMMAND anima_example_make_sample_anima ${sample})
set_tests_properties(Examples.MakeSampleAnima PROPERTIES FIXTURES_SETUP anima_sample)
add_test(NAME Examples.PlayAnima COMMAND anima_example_play_anima ${sample} 2)
set_tests_properties(Examples.PlayAnima PROPERTIES FIXTURES_REQUIRED anima_sample
                     PASS_REGULAR_EXPRESSION "played walk \\(packed\\) for 2.00 s: [0-9]+ vertices")
add_test(NAME Examples.BlendLayers COMMAND anima_example_blend_layers)
add_test(NAME Examples.IkFeetLookAt COMMAND anima_example_ik_feet_look_at)
add_test(NAME Examples.AnimationGraph COMMAND anima_example_animation_graph)
add_test(NAME Examples.CharacterLocomotion COMMAND anima_example_character_locomotion)
add_test(NAME Examples.RetargetClip COMMAND anima_example_retarget_clip)
if(TARGET anima_example_ragdoll)
  add_test(NAME Examples.Ragdoll COMMAND anima_example_ragdoll)
endif()
if(TARGET anima_example_lipsync_face)
  add_test(NAME Examples.LipsyncFace COMMAND anima_example_lipsync_face)
endif()

# The player links neither an importer nor GL nor Bullet: read from the binary itself (its
# needed shared libraries, and the static code linked in).
add_test(NAME Examples.PlayAnimaLinksOnlyTheRuntime
         COMMAND ${CMAKE_COMMAND} -DBINARY=$<TARGET_FILE:anima_example_play_anima>
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/check_runtime_only.cmake)

# Configured on their own against the installed package (cmake --install), built and run.
add_test(NAME Examples.BuildAgainstTheInstalledPackage
         COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${CMAKE_BINARY_DIR} -DSOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}
                 -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/installed -DGENERATOR=${CMAKE_GENERATOR}
                 -DSANITIZE=${ANIMA_SANITIZE} -DCXX=${CMAKE_CXX_COMPILER} -DSAMPLE=${sample}
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/build_against_install.cmake)
set_tests_properties(Examples.BuildAgainstTheInstalledPackage PROPERTIES FIXTURES_REQUIRED anima_sample TIMEOUT 900
                     RUN_SERIAL TRUE)
