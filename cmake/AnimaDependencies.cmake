# Every third-party dependency, found once. All come from Debian 12 packages (see setup.sh).
find_package(glm REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(Threads REQUIRED)

add_library(anima_warnings INTERFACE)
target_compile_options(anima_warnings INTERFACE -Wall -Wextra -Wpedantic -Wno-missing-field-initializers -Wno-restrict)
target_compile_definitions(anima_warnings INTERFACE GLM_FORCE_CXX17 GLM_ENABLE_EXPERIMENTAL)

if(ANIMA_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

if(ANIMA_BUILD_TESTS)
  find_package(GTest REQUIRED)
endif()
