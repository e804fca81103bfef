#include "sim/video_recorder.h"

#include <dlfcn.h>

#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

namespace skyprune::sim {

namespace {

using CreateFn = render::FrameSink* (*)(const render::VideoOptions*, double, char*, unsigned long);

CreateFn loadModule() {
  static CreateFn create = nullptr;
  if (create != nullptr) return create;
  std::vector<std::filesystem::path> candidates;
  if (const char* env = std::getenv("SKYPRUNE_VIDEO_MODULE")) candidates.emplace_back(env);
  std::error_code ec;
  const std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    candidates.push_back(exe.parent_path() / "libskyprune_video.so");
    candidates.push_back(exe.parent_path().parent_path() / "libskyprune_video.so");
    // Installed (cmake --install): PREFIX/bin/skyprune and PREFIX/lib/skyprune/libskyprune_video.so.
    candidates.push_back(exe.parent_path().parent_path() / "lib" / "skyprune" / "libskyprune_video.so");
  }
#ifdef SKYPRUNE_VIDEO_MODULE_DIR
  candidates.push_back(std::filesystem::path(SKYPRUNE_VIDEO_MODULE_DIR) / "libskyprune_video.so");
#endif
  std::string tried;
  for (const auto& path : candidates) {
    if (!std::filesystem::exists(path)) {
      tried += "\n  " + path.string() + ": not there";
      continue;
    }
    // Kept loaded for the life of the process: the sinks it makes live in it.
    void* handle = dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
    if (handle == nullptr) {
      tried += "\n  " + path.string() + ": " + dlerror();
      continue;
    }
    create = reinterpret_cast<CreateFn>(dlsym(handle, "skyprune_create_frame_sink"));
    if (create != nullptr) return create;
    tried += "\n  " + path.string() + ": no entry point skyprune_create_frame_sink";
  }
  throw VideoError("cannot load the video module libskyprune_video.so (build it with the project, or point "
                   "SKYPRUNE_VIDEO_MODULE at it); tried:" + tried);
}

}  // namespace

std::unique_ptr<render::FrameSink> openVideo(const VideoOptions& o, double frame_rate_hz) {
  const CreateFn create = loadModule();
  char error[1024] = {0};
  render::FrameSink* sink = create(&o, frame_rate_hz, error, sizeof error);
  if (sink == nullptr) throw VideoError(error);
  return std::unique_ptr<render::FrameSink>(sink);
}

}  // namespace skyprune::sim
