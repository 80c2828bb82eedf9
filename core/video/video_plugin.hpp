#pragma once
// The video plugin (gd_video.so): everything that needs OpenCV's videoio, which pulls in
// FFmpeg and ~100 more shared libraries. Loading them costs ~0.08 s of CPU at every process
// start, so the tools load the plugin only when a video is actually read or written
// (core/video_backend.cpp).
#include <filesystem>
#include <memory>
#include <string>

#include "core/frame_sink.hpp"
#include "core/frame_source.hpp"

namespace gd {

struct VideoBackend {
  int abi_version;
  std::unique_ptr<FrameSource> (*open_source)(const std::string& file, const FrameSourceOptions&);
  std::unique_ptr<FrameSink> (*create_sink)(const std::filesystem::path& path,
                                            const FrameSinkOptions&);
};

inline constexpr int kVideoBackendAbi = 1;
inline constexpr const char* kVideoBackendSymbol = "gd_video_backend_v1";

namespace video {
std::unique_ptr<FrameSource> open_video_source(const std::string& file, const FrameSourceOptions&);
std::unique_ptr<FrameSink> create_video_sink(const std::filesystem::path& path,
                                             const FrameSinkOptions&);
}  // namespace video

}  // namespace gd
