#include "render/egl_context.h"

#include <EGL/egl.h>
#include <EGL/eglext.h>
#define GL_GLEXT_PROTOTYPES 1
#include <GL/gl.h>

#include <cstdlib>
#include <string_view>
#include <vector>

namespace skyprune::render {

namespace {

std::string eglErrorName(EGLint code) {
  switch (code) {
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
    case EGL_BAD_SURFACE: return "EGL_BAD_SURFACE";
    case EGL_CONTEXT_LOST: return "EGL_CONTEXT_LOST";
    default: return "EGL error " + std::to_string(code);
  }
}

std::string lastEglError() { return eglErrorName(eglGetError()); }

bool hasExtension(const char* list, std::string_view name) {
  if (list == nullptr) return false;
  const std::string_view all(list);
  size_t pos = 0;
  while ((pos = all.find(name, pos)) != std::string_view::npos) {
    const size_t end = pos + name.size();
    const bool starts = pos == 0 || all[pos - 1] == ' ';
    const bool ends = end == all.size() || all[end] == ' ';
    if (starts && ends) return true;
    pos = end;
  }
  return false;
}

template <typename Fn>
Fn loadEgl(const char* name) {
  return reinterpret_cast<Fn>(eglGetProcAddress(name));
}

struct Candidate {
  EGLenum platform;
  void* native;  // EGLDeviceEXT or EGL_DEFAULT_DISPLAY
  std::string label;
};

// Initialises the display and creates a surfaceless GL 3.3 core context on it. Returns "" on success,
// else why it failed (the caller tries the next candidate).
std::string tryCreate(PFNEGLGETPLATFORMDISPLAYEXTPROC getPlatformDisplay, const Candidate& c, EGLDisplay& dpy_out,
                      EGLContext& ctx_out) {
  EGLDisplay dpy = getPlatformDisplay(c.platform, c.native, nullptr);
  if (dpy == EGL_NO_DISPLAY) return "eglGetPlatformDisplayEXT failed: " + lastEglError();
  EGLint major = 0, minor = 0;
  if (eglInitialize(dpy, &major, &minor) != EGL_TRUE) return "eglInitialize failed: " + lastEglError();
  const char* exts = eglQueryString(dpy, EGL_EXTENSIONS);
  if (!hasExtension(exts, "EGL_KHR_surfaceless_context")) return "no EGL_KHR_surfaceless_context";
  if (eglBindAPI(EGL_OPENGL_API) != EGL_TRUE) return "eglBindAPI(EGL_OPENGL_API) failed: " + lastEglError();

  const EGLint config_attribs[] = {EGL_SURFACE_TYPE, EGL_PBUFFER_BIT, EGL_RENDERABLE_TYPE, EGL_OPENGL_BIT,
                                   EGL_RED_SIZE, 8, EGL_GREEN_SIZE, 8, EGL_BLUE_SIZE, 8, EGL_NONE};
  EGLConfig config = nullptr;
  EGLint n_configs = 0;
  if (eglChooseConfig(dpy, config_attribs, &config, 1, &n_configs) != EGL_TRUE || n_configs < 1) {
    // Drawing goes to FBOs only, so a context without a config is as good where it is offered.
    if (!hasExtension(exts, "EGL_KHR_no_config_context")) return "no EGL config with OpenGL and pbuffer support";
    config = EGL_NO_CONFIG_KHR;
  }
  const EGLint context_attribs[] = {EGL_CONTEXT_MAJOR_VERSION, 3, EGL_CONTEXT_MINOR_VERSION, 3,
                                    EGL_CONTEXT_OPENGL_PROFILE_MASK, EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT, EGL_NONE};
  EGLContext ctx = eglCreateContext(dpy, config, EGL_NO_CONTEXT, context_attribs);
  if (ctx == EGL_NO_CONTEXT) return "eglCreateContext (OpenGL 3.3 core) failed: " + lastEglError();
  if (eglMakeCurrent(dpy, EGL_NO_SURFACE, EGL_NO_SURFACE, ctx) != EGL_TRUE) {
    const std::string why = "eglMakeCurrent (surfaceless) failed: " + lastEglError();
    eglDestroyContext(dpy, ctx);
    return why;
  }
  dpy_out = dpy;
  ctx_out = ctx;
  return "";
}

// The EGL devices, in enumeration order (none when the client cannot enumerate them).
std::vector<EGLDeviceEXT> enumerateDevices(const char* client_exts, PFNEGLQUERYDEVICESEXTPROC queryDevices,
                                           PFNEGLQUERYDEVICESTRINGEXTPROC queryDeviceString) {
  std::vector<EGLDeviceEXT> devices;
  const bool can_enumerate = queryDevices != nullptr && queryDeviceString != nullptr &&
                             hasExtension(client_exts, "EGL_EXT_platform_device");
  if (can_enumerate) {
    EGLint n = 0;
    if (queryDevices(0, nullptr, &n) == EGL_TRUE && n > 0) {
      devices.resize(static_cast<size_t>(n));
      if (queryDevices(n, devices.data(), &n) != EGL_TRUE) {
        throw RenderError("eglQueryDevicesEXT failed: " + lastEglError());
      }
      devices.resize(static_cast<size_t>(n));
    }
  }
  return devices;
}

// What to try, in order: hardware devices, then software ones, each in enumeration order, then
// Mesa's surfaceless platform; or only the device SKYPRUNE_EGL_DEVICE names.
std::vector<Candidate> candidatesToTry(const char* client_exts, const std::vector<EGLDeviceEXT>& devices,
                                       PFNEGLQUERYDEVICESTRINGEXTPROC queryDeviceString) {
  std::vector<Candidate> candidates;
  std::vector<Candidate> software;
  for (size_t i = 0; i < devices.size(); ++i) {
    const char* dev_exts = queryDeviceString(devices[i], EGL_EXTENSIONS);
    const bool is_software = hasExtension(dev_exts, "EGL_MESA_device_software");
    std::string label = "EGL device " + std::to_string(i);
    if (hasExtension(dev_exts, "EGL_EXT_device_drm")) {
      const char* node = queryDeviceString(devices[i], EGL_DRM_DEVICE_FILE_EXT);
      if (node != nullptr) label += std::string(" (") + node + ")";
    }
    if (is_software) label += " (software)";
    Candidate c{EGL_PLATFORM_DEVICE_EXT, devices[i], label};
    (is_software ? software : candidates).push_back(c);
  }

  if (const char* forced = std::getenv("SKYPRUNE_EGL_DEVICE"); forced != nullptr && *forced != '\0') {
    char* end = nullptr;
    const long index = std::strtol(forced, &end, 10);
    if (end == forced || *end != '\0' || index < 0 || index >= static_cast<long>(devices.size())) {
      throw RenderError("SKYPRUNE_EGL_DEVICE=" + std::string(forced) + " is not a valid EGL device index: " +
                        std::to_string(devices.size()) + " device(s) found (valid: 0.." +
                        std::to_string(static_cast<long>(devices.size()) - 1) + ")");
    }
    const char* dev_exts = queryDeviceString(devices[static_cast<size_t>(index)], EGL_EXTENSIONS);
    return {Candidate{EGL_PLATFORM_DEVICE_EXT, devices[static_cast<size_t>(index)],
                      "EGL device " + std::to_string(index) +
                          (hasExtension(dev_exts, "EGL_MESA_device_software") ? " (software)" : "")}};
  }
  candidates.insert(candidates.end(), software.begin(), software.end());
  if (hasExtension(client_exts, "EGL_MESA_platform_surfaceless")) {
    candidates.push_back({EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, "Mesa surfaceless platform"});
  }
  return candidates;
}

}  // namespace

EglContext::EglContext() {
  const char* client_exts = eglQueryString(EGL_NO_DISPLAY, EGL_EXTENSIONS);
  if (client_exts == nullptr) {
    throw RenderError("EGL is not usable: no client extensions (install Mesa's EGL: libegl-mesa0)");
  }
  auto getPlatformDisplay = loadEgl<PFNEGLGETPLATFORMDISPLAYEXTPROC>("eglGetPlatformDisplayEXT");
  if (getPlatformDisplay == nullptr || !hasExtension(client_exts, "EGL_EXT_platform_base")) {
    throw RenderError("EGL lacks EGL_EXT_platform_base (install Mesa's EGL: libegl-mesa0)");
  }
  auto queryDevices = loadEgl<PFNEGLQUERYDEVICESEXTPROC>("eglQueryDevicesEXT");
  auto queryDeviceString = loadEgl<PFNEGLQUERYDEVICESTRINGEXTPROC>("eglQueryDeviceStringEXT");
  const std::vector<EGLDeviceEXT> devices = enumerateDevices(client_exts, queryDevices, queryDeviceString);
  const std::vector<Candidate> candidates = candidatesToTry(client_exts, devices, queryDeviceString);
  if (candidates.empty()) {
    throw RenderError("no EGL device found (install Mesa's EGL: libegl-mesa0, and its drivers: libgl1-mesa-dri)");
  }

  std::string failures;
  for (const Candidate& c : candidates) {
    EGLDisplay dpy = EGL_NO_DISPLAY;
    EGLContext ctx = EGL_NO_CONTEXT;
    const std::string why = tryCreate(getPlatformDisplay, c, dpy, ctx);
    if (why.empty()) {
      display_ = dpy;
      context_ = ctx;
      const auto* renderer = reinterpret_cast<const char*>(glGetString(GL_RENDERER));
      const auto* version = reinterpret_cast<const char*>(glGetString(GL_VERSION));
      description_ = c.label + " / GL " + (renderer ? renderer : "?") + " / " + (version ? version : "?");
      return;
    }
    failures += "\n  " + c.label + ": " + why;
  }
  throw RenderError("no EGL device could create an OpenGL 3.3 core context (install Mesa: libegl-mesa0 "
                    "libgl1-mesa-dri):" + failures);
}

EglContext::~EglContext() {
  // The display is not terminated: EGL displays are per device and process-wide, and terminating one
  // would pull it from under any other live context on the same device.
  if (context_ == nullptr) return;
  if (eglGetCurrentContext() == context_) eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
  eglDestroyContext(display_, context_);
}

void EglContext::makeCurrent() const {
  if (eglGetCurrentContext() == context_) return;
  if (eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, context_) != EGL_TRUE) {
    throw RenderError("eglMakeCurrent failed: " + lastEglError());
  }
}

}  // namespace skyprune::render
