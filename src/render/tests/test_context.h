#pragma once
// The render tests' shared headless context: created once per test binary; tests that need it
// start with REQUIRE_EGL(), which skips (with the reason) where no EGL display exists.
#include <gtest/gtest.h>

#include "anima/render/context.h"
#include "anima/render/renderer.h"

namespace anima::render::test {

inline HeadlessContext* shared_context() {
  static auto context = HeadlessContext::create();
  return context ? context->get() : nullptr;
}

// Offscreen options of the pixel tests: a size, a clear colour nothing in the scene has, no grid.
inline RenderOptions plain_options(int width, int height, vec3 clear) {
  RenderOptions o;
  o.width = width;
  o.height = height;
  o.clear_color = clear;
  o.grid = false;
  return o;
}

}  // namespace anima::render::test

#define REQUIRE_EGL()                                                               \
  ::anima::render::HeadlessContext* ctx = ::anima::render::test::shared_context(); \
  if (ctx == nullptr)                                                               \
  GTEST_SKIP() << "no EGL display: " << ::anima::render::HeadlessContext::create().error().message()
