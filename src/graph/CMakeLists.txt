anima_add_module(graph SOURCES clip_set.cpp blend_space.cpp compile.cpp instance.cpp foot_contacts.cpp
                 PUBLIC_DEPS anima::mixer anima::compress anima::runtime)
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/tests/graph_test.cpp)
  anima_add_test(graph_test SOURCES tests/blend_space_test.cpp tests/compile_test.cpp tests/graph_test.cpp tests/foot_contacts_test.cpp
                 DEPS anima::graph anima::offline anima::procedural)
  # Own binary: it replaces the global operator new to count allocations.
  anima_add_test(graph_alloc_test SOURCES tests/no_alloc_test.cpp DEPS anima::graph anima::offline anima::procedural)
endif()

# Graph files (JSON): a module of their own, so the runtime graph needs no JSON library.
if(TARGET nlohmann_json::nlohmann_json)
  anima_add_module(graph_json SOURCES json/graph_json.cpp PUBLIC_DEPS anima::graph PRIVATE_DEPS nlohmann_json::nlohmann_json)
  anima_add_test(graph_json_test SOURCES tests/graph_json_test.cpp DEPS anima::graph_json anima::offline anima::procedural)
endif()
