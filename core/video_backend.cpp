#include "core/video_backend.hpp"

#include <dlfcn.h>

#include <cstdlib>
#include <filesystem>
#include <vector>

#include "core/error.hpp"

namespace gd {

namespace fs = std::filesystem;

namespace {

struct Loaded {
  const VideoBackend* backend = nullptr;
  std::string error;
};

Loaded load() {
  std::vector<std::string> candidates;
  if (const char* env = std::getenv("GD_VIDEO_PLUGIN"); env && *env) candidates.emplace_back(env);
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) candidates.push_back((exe.parent_path().parent_path() / "lib" / "gd_video.so").string());
  candidates.emplace_back(GD_VIDEO_PLUGIN_BUILD_PATH);
  Loaded l;
  for (const auto& c : candidates) {
    if (!fs::exists(c, ec)) continue;
    // RTLD_LOCAL: the plugin's own copy of the frame base classes stays private to it.
    void* h = ::dlopen(c.c_str(), RTLD_NOW | RTLD_LOCAL);
    if (!h) {
      l.error += std::string(" ") + ::dlerror() + ";";
      continue;
    }
    using Entry = const VideoBackend* (*)();
    auto entry = reinterpret_cast<Entry>(::dlsym(h, kVideoBackendSymbol));
    const VideoBackend* b = entry ? entry() : nullptr;
    if (b && b->abi_version == kVideoBackendAbi) {
      l.backend = b;  // never dlclose'd: objects it made may live until exit
      return l;
    }
    l.error += " " + c + ": not a matching granudrop video plugin;";
    ::dlclose(h);
  }
  if (l.error.empty()) l.error = " gd_video.so not found (set GD_VIDEO_PLUGIN to its path)";
  return l;
}

}  // namespace

const VideoBackend& video_backend() {
  // Loaded once per process: the plugin is a read-only function table after loading.
  static const Loaded loaded = load();
  if (!loaded.backend) throw Error("video", "video support unavailable:" + loaded.error);
  return *loaded.backend;
}

std::unique_ptr<FrameSource> open_video(const std::string& file, const FrameSourceOptions& opt) {
  return video_backend().open_source(file, opt);
}

}  // namespace gd
