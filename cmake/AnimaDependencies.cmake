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

# Bullet (libbullet-dev, single precision): CMake's own FindBullet module; Debian's BulletConfig is
# broken (see ../shared/docs/STACK.md). Wrapped as one imported target with system includes so
# Bullet's headers do not trip our warnings. Only physics_bullet links it.
find_package(Bullet REQUIRED MODULE)
add_library(anima_bullet INTERFACE)
target_include_directories(anima_bullet SYSTEM INTERFACE ${BULLET_INCLUDE_DIRS})
target_link_libraries(anima_bullet INTERFACE ${BULLET_LIBRARIES})
