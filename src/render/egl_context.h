// A headless OpenGL 3.3 core context through EGL, with no window system and no display server.
//
// Device choice: EGL_EXT_device_enumeration lists the devices; a hardware device (one with a DRM
// node that is not a software rasteriser) is tried first, then Mesa's software device (llvmpipe),
// and if no device can be initialised, the EGL_MESA_platform_surfaceless display. The environment
// variable SKYPRUNE_EGL_DEVICE=<index> forces one device of the enumeration (no fallback).
// The context is surfaceless (EGL_KHR_surfaceless_context): all drawing goes to framebuffer objects.
#pragma once

#include "render/render_error.h"

#include <string>

namespace skyprune::render {

class EglContext {
 public:
  /// Creates the display and context and makes the context current on this thread.
  /// Throws RenderError saying what is missing.
  EglContext();
  ~EglContext();
  EglContext(const EglContext&) = delete;
  EglContext& operator=(const EglContext&) = delete;

  /// Makes this context current on the calling thread (a context is current on one thread at a time).
  void makeCurrent() const;

  /// Which device and renderer were chosen, e.g. "EGL device 1 (software) / GL llvmpipe (LLVM 15.0.6, 256 bits)".
  const std::string& description() const { return description_; }

 private:
  void* display_ = nullptr;  // EGLDisplay, kept opaque so users need not include EGL headers
  void* context_ = nullptr;  // EGLContext
  std::string description_;
};

}  // namespace skyprune::render
