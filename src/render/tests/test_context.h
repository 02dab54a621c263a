#pragma once
// The render tests' shared headless context: created once per test binary; tests that need it
// start with REQUIRE_EGL(), which skips (with the reason) where no EGL display exists.
#include <gtest/gtest.h>

#include "anima/render/context.h"

namespace anima::render::test {

inline HeadlessContext* shared_context() {
  static auto context = HeadlessContext::create();
  return context ? context->get() : nullptr;
}

}  // namespace anima::render::test

#define REQUIRE_EGL()                                                               \
  ::anima::render::HeadlessContext* ctx = ::anima::render::test::shared_context(); \
  if (ctx == nullptr)                                                               \
  GTEST_SKIP() << "no EGL display: " << ::anima::render::HeadlessContext::create().error().message()
