# The Character: stick-driven locomotion, the animation graph, the capsule, feet and look-at.
anima_add_module(character SOURCES locomotion.cpp character.cpp metrics.cpp course.cpp foot_lock.cpp lod.cpp PUBLIC_DEPS anima::graph anima::ik)
# The tests drive the procedural character (character_procedural, defined after offline).
anima_add_test(character_test SOURCES tests/locomotion_test.cpp tests/character_test.cpp tests/course_test.cpp tests/lod_test.cpp
               DEPS anima::character anima::character_procedural)
# Own binary: it replaces the global operator new to count allocations.
anima_add_test(character_alloc_test SOURCES tests/no_alloc_test.cpp DEPS anima::character anima::offline anima::procedural)
# Character files (JSON: stick courses; the character description): a module of their own, so
# the Character needs no JSON library.
if(TARGET nlohmann_json::nlohmann_json)
  anima_add_module(character_json SOURCES json/character_json.cpp PUBLIC_DEPS anima::character
                   PRIVATE_DEPS anima::graph_json nlohmann_json::nlohmann_json)
  anima_add_test(character_json_test SOURCES tests/character_json_test.cpp DEPS anima::character_json)
endif()
