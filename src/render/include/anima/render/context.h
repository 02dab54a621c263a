#pragma once
// HeadlessContext: an offscreen OpenGL 4.5 core context through EGL, with no window system
// (EGL_MESA_platform_surfaceless; Mesa's llvmpipe works on machines without a GPU).
// Rendering goes to framebuffer objects; there is no default framebuffer.
//
// The context is made current on the creating thread. Everything that uses GL (SceneRenderer)
// must be used on that thread and destroyed before the context. The EGL display itself stays
// initialized until the process exits (it is shared by all contexts).

#include <memory>
#include <string>

#include "anima/core/result.h"

namespace anima::render {

// An OpenGL 4.5 core context the renderer can draw with: headless (below) or a window's (the
// viewer's GLFW window). One code path renders for both.
class GlContext {
 public:
  virtual ~GlContext() = default;
  virtual Status make_current() const = 0;
  // "OpenGL 4.5 (Core Profile) Mesa 22.3.6 / llvmpipe (LLVM 15.0.6, 256 bits)".
  virtual const std::string& description() const = 0;
};

class HeadlessContext final : public GlContext {
 public:
  // Fails with a clear Error (no libEGL, no surfaceless platform, no 4.5 core context, ...).
  static Result<std::unique_ptr<HeadlessContext>> create();

  ~HeadlessContext() override;
  HeadlessContext(const HeadlessContext&) = delete;
  HeadlessContext& operator=(const HeadlessContext&) = delete;

  // "OpenGL 4.5 (Core Profile) Mesa 22.3.6 / llvmpipe (LLVM 15.0.6, 256 bits)".
  const std::string& description() const override { return description_; }

  // Makes the context current on the calling thread again (after another context was used).
  Status make_current() const override;

 private:
  HeadlessContext() = default;
  void* display_ = nullptr;
  void* context_ = nullptr;
  std::string description_;
};

}  // namespace anima::render
