# Every third-party dependency, found once, and only for the parts that are built. All come
# from Debian 12 packages (see setup.sh). The runtime needs GLM and TBB only.
find_package(glm REQUIRED)
find_package(TBB REQUIRED)
find_package(Threads REQUIRED)
find_package(PkgConfig)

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

# Header-only JSON: the importers, Rhubarb's JSON tracks, the tool; tests that read JSON data.
if(ANIMA_WITH_IMPORTERS OR ANIMA_WITH_LIPSYNC)
  find_package(nlohmann_json 3 REQUIRED)
else()
  find_package(nlohmann_json 3 QUIET)
endif()

if(ANIMA_WITH_IMPORTERS OR ANIMA_WITH_RENDER)
  pkg_check_modules(STB REQUIRED IMPORTED_TARGET stb)  # PNG (the image module)
endif()

if(ANIMA_WITH_IMPORTERS)
  find_package(TinyGLTF REQUIRED)
  find_package(assimp 5.2 REQUIRED)
endif()

if(ANIMA_WITH_RENDER)
  pkg_check_modules(EPOXY REQUIRED IMPORTED_TARGET epoxy)
endif()

if(ANIMA_WITH_VIEWER)
  pkg_check_modules(GLFW3 REQUIRED IMPORTED_TARGET glfw3)
  pkg_check_modules(IMGUI REQUIRED IMPORTED_TARGET imgui)
endif()

# Bullet (libbullet-dev, single precision): CMake's own FindBullet module; Debian's BulletConfig is
# broken (see ../shared/docs/STACK.md). Wrapped as one interface target with system includes so
# Bullet's headers do not trip our warnings. Only physics_bullet links it.
if(ANIMA_WITH_BULLET)
  find_package(Bullet REQUIRED MODULE)
  add_library(anima_bullet INTERFACE)
  target_include_directories(anima_bullet SYSTEM INTERFACE ${BULLET_INCLUDE_DIRS})
  target_link_libraries(anima_bullet INTERFACE ${BULLET_LIBRARIES})
endif()

if(ANIMA_WITH_MESHOPT)
  find_package(meshoptimizer REQUIRED)
endif()

if(ANIMA_WITH_LIPSYNC)
  pkg_check_modules(SNDFILE REQUIRED IMPORTED_TARGET sndfile)
  pkg_check_modules(SAMPLERATE REQUIRED IMPORTED_TARGET samplerate)
  find_library(ESPEAK_NG_LIBRARY espeak-ng REQUIRED)
  # pocketsphinx's pkg-config file names /usr/include/sphinxbase, which Debian does not ship: the
  # include dirs are found by hand.
  find_path(POCKETSPHINX_INCLUDE_DIR pocketsphinx.h PATH_SUFFIXES pocketsphinx REQUIRED)
  find_path(SPHINXBASE_INCLUDE_DIR sphinxbase/fsg_model.h PATHS /usr/include/x86_64-linux-gnu REQUIRED)
  find_library(POCKETSPHINX_LIBRARY pocketsphinx REQUIRED)
  find_library(SPHINXBASE_LIBRARY sphinxbase REQUIRED)
endif()

if(ANIMA_BUILD_TOOL)
  find_package(CLI11 REQUIRED)
endif()
