#include "anima/render/context.h"

#include <dlfcn.h>
#include <epoxy/egl.h>
#include <epoxy/gl.h>

#include <cstdio>

namespace anima::render {
namespace {

std::string egl_error_name(EGLint e) {
  switch (e) {
    case EGL_SUCCESS: return "EGL_SUCCESS";
    case EGL_NOT_INITIALIZED: return "EGL_NOT_INITIALIZED";
    case EGL_BAD_ACCESS: return "EGL_BAD_ACCESS";
    case EGL_BAD_ALLOC: return "EGL_BAD_ALLOC";
    case EGL_BAD_ATTRIBUTE: return "EGL_BAD_ATTRIBUTE";
    case EGL_BAD_CONFIG: return "EGL_BAD_CONFIG";
    case EGL_BAD_CONTEXT: return "EGL_BAD_CONTEXT";
    case EGL_BAD_DISPLAY: return "EGL_BAD_DISPLAY";
    case EGL_BAD_MATCH: return "EGL_BAD_MATCH";
    case EGL_BAD_PARAMETER: return "EGL_BAD_PARAMETER";
    default: {
      char buf[32];
      std::snprintf(buf, sizeof buf, "0x%04x", static_cast<unsigned>(e));
      return buf;
    }
  }
}

Error egl_failure(const std::string& what) {
  return make_error(what + " (" + egl_error_name(eglGetError()) + ")", "EGL");
}

}  // namespace

Result<std::unique_ptr<HeadlessContext>> HeadlessContext::create() {
  // libepoxy aborts the process when it cannot load libEGL; check first so a machine without
  // EGL gets an Error instead.
  if (void* lib = ::dlopen("libEGL.so.1", RTLD_LAZY | RTLD_LOCAL); lib != nullptr) {
    ::dlclose(lib);
  } else {
    return make_error("libEGL.so.1 cannot be loaded: install libegl1 and Mesa (libegl-mesa0, libgl1-mesa-dri)",
                      "EGL");
  }
  if (!epoxy_has_egl_extension(EGL_NO_DISPLAY, "EGL_EXT_platform_base"))
    return make_error("no EGL driver is available (libEGL offers no platforms): install Mesa's EGL "
                      "(libegl-mesa0, libgl1-mesa-dri) or a GPU driver with EGL",
                      "EGL");

  // Mesa's surfaceless platform first (works everywhere Mesa is, llvmpipe included); then the
  // first EGL device that initializes (headless NVIDIA drivers offer that instead).
  EGLDisplay display = EGL_NO_DISPLAY;
  std::string tried;
  if (epoxy_has_egl_extension(EGL_NO_DISPLAY, "EGL_MESA_platform_surfaceless")) {
    display = eglGetPlatformDisplayEXT(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr);
    EGLint major = 0, minor = 0;
    if (display != EGL_NO_DISPLAY && !eglInitialize(display, &major, &minor)) display = EGL_NO_DISPLAY;
    tried = "surfaceless (" + egl_error_name(eglGetError()) + ")";
  }
  if (display == EGL_NO_DISPLAY && epoxy_has_egl_extension(EGL_NO_DISPLAY, "EGL_EXT_platform_device") &&
      (epoxy_has_egl_extension(EGL_NO_DISPLAY, "EGL_EXT_device_enumeration") ||
       epoxy_has_egl_extension(EGL_NO_DISPLAY, "EGL_EXT_device_base"))) {
    EGLDeviceEXT devices[16];
    EGLint count = 0;
    if (eglQueryDevicesEXT(16, devices, &count))
      for (EGLint i = 0; i < count && display == EGL_NO_DISPLAY; ++i) {
        display = eglGetPlatformDisplayEXT(EGL_PLATFORM_DEVICE_EXT, devices[i], nullptr);
        EGLint major = 0, minor = 0;
        if (display != EGL_NO_DISPLAY && !eglInitialize(display, &major, &minor)) display = EGL_NO_DISPLAY;
      }
    tried += std::string(tried.empty() ? "" : ", ") + std::to_string(count) + " EGL device(s)";
  }
  if (display == EGL_NO_DISPLAY)
    return make_error("no headless EGL display (tried: " + (tried.empty() ? std::string("nothing available") : tried) +
                          "): headless rendering needs Mesa's EGL (libegl-mesa0) or a GPU driver with EGL devices",
                      "EGL");

  // The display is never terminated: EGL displays are process-wide singletons shared by every
  // context, and eglTerminate unloads the driver (which leaks inside Mesa and makes the next
  // context pay the driver start-up again).
  auto fail = [&](const std::string& what) -> Error { return egl_failure(what); };
  if (!eglBindAPI(EGL_OPENGL_API)) return fail("desktop OpenGL is not available through EGL");

  const EGLint config_attribs[] = {EGL_SURFACE_TYPE, EGL_PBUFFER_BIT, EGL_RENDERABLE_TYPE, EGL_OPENGL_BIT,
                                   EGL_RED_SIZE, 8, EGL_GREEN_SIZE, 8, EGL_BLUE_SIZE, 8, EGL_NONE};
  EGLConfig config = nullptr;
  EGLint config_count = 0;
  if (!eglChooseConfig(display, config_attribs, &config, 1, &config_count) || config_count < 1)
    return fail("no EGL config for desktop OpenGL with 8-bit RGB");

  // Asking for 3.3 core gets the highest core version the driver has (4.5 on llvmpipe), which is
  // then checked below; a fixed newer request would be refused by drivers that stop short of it.
  const EGLint context_attribs[] = {EGL_CONTEXT_MAJOR_VERSION, 3, EGL_CONTEXT_MINOR_VERSION, 3,
                                    EGL_CONTEXT_OPENGL_PROFILE_MASK, EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT,
                                    EGL_NONE};
  EGLContext context = eglCreateContext(display, config, EGL_NO_CONTEXT, context_attribs);
  if (context == EGL_NO_CONTEXT) return fail("cannot create an OpenGL 3.3+ core context");
  if (!eglMakeCurrent(display, EGL_NO_SURFACE, EGL_NO_SURFACE, context)) {
    Error e = egl_failure("cannot make the context current without a surface");
    eglDestroyContext(display, context);
    return e;
  }

  const int gl_version = epoxy_gl_version();  // 45 for 4.5
  if (gl_version < 45) {
    const auto* version = reinterpret_cast<const char*>(glGetString(GL_VERSION));
    eglMakeCurrent(display, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
    eglDestroyContext(display, context);
    return make_error(std::string("OpenGL 4.5 core is needed, the driver gives ") + (version ? version : "?"), "EGL");
  }

  std::unique_ptr<HeadlessContext> result(new HeadlessContext());
  result->display_ = display;
  result->context_ = context;
  const auto* version = reinterpret_cast<const char*>(glGetString(GL_VERSION));
  const auto* renderer = reinterpret_cast<const char*>(glGetString(GL_RENDERER));
  result->description_ = std::string("OpenGL ") + (version ? version : "?") + " / " + (renderer ? renderer : "?");
  return result;
}

HeadlessContext::~HeadlessContext() {
  if (display_ == nullptr) return;
  eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
  eglDestroyContext(display_, context_);
}

Status HeadlessContext::make_current() const {
  if (!eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, context_))
    return egl_failure("cannot make the context current");
  return ok();
}

}  // namespace anima::render
