# anima_add_module(NAME SOURCES ... [PUBLIC_DEPS ...] [PRIVATE_DEPS ...])
# Declares the library anima_<NAME> with alias anima::<NAME>; public headers live in
# src/<NAME>/include/anima/<NAME>/.
function(anima_add_module name)
  cmake_parse_arguments(M "" "" "SOURCES;PUBLIC_DEPS;PRIVATE_DEPS" ${ARGN})
  add_library(anima_${name} ${M_SOURCES})
  add_library(anima::${name} ALIAS anima_${name})
  target_include_directories(anima_${name} PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
  target_link_libraries(anima_${name} PUBLIC ${M_PUBLIC_DEPS} PRIVATE ${M_PRIVATE_DEPS} anima_warnings)
  set_target_properties(anima_${name} PROPERTIES POSITION_INDEPENDENT_CODE ON)
endfunction()

# anima_add_test(NAME SOURCES ... DEPS ...): a GoogleTest executable registered with ctest.
# Tests get ANIMA_ASSETS_DIR as a compile definition and skip (GTEST_SKIP) when it is absent.
function(anima_add_test name)
  if(NOT ANIMA_BUILD_TESTS)
    return()
  endif()
  cmake_parse_arguments(T "" "" "SOURCES;DEPS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE ${T_DEPS} anima_test_support GTest::gtest_main anima_warnings)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60
                       PROPERTIES ENVIRONMENT "ANIMA_ASSETS_DIR=${ANIMA_ASSETS_DIR}")
endfunction()
