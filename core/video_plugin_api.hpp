#pragma once
// The interface of the codec plugin (gd_video.so, built from core/video/): everything that needs
// OpenCV's videoio or imgcodecs, which pull in FFmpeg, GDAL, GDCM and ~140 more shared libraries.
// Loading them costs 0.15–0.3 s at every process start, so the tools load the plugin only when a
// video, or an image in a format core does not decode itself (JPEG, say; core/image_file.hpp), is
// actually read or written (core/video_backend.cpp).
#include <filesystem>
#include <memory>
#include <string>

#include "core/frame_sink.hpp"
#include "core/frame_source.hpp"
#include "core/png_codec.hpp"

namespace gd {

struct VideoBackend {
  int abi_version;
  std::unique_ptr<FrameSource> (*open_source)(const std::string& file, const FrameSourceOptions&);
  std::unique_ptr<FrameSink> (*create_sink)(const std::filesystem::path& path,
                                            const FrameSinkOptions&);
  // A still image through imgcodecs (IMREAD_ANYDEPTH | IMREAD_ANYCOLOR); page >= 0: that page
  // of a multi-page file.
  ImageRead (*read_image)(const std::string& file, long page);
};

inline constexpr int kVideoBackendAbi = 2;
inline constexpr const char* kVideoBackendSymbol = "gd_video_backend_v2";

namespace video {
std::unique_ptr<FrameSource> open_video_source(const std::string& file, const FrameSourceOptions&);
std::unique_ptr<FrameSink> create_video_sink(const std::filesystem::path& path,
                                             const FrameSinkOptions&);
ImageRead read_image_file(const std::string& file, long page);
}  // namespace video

}  // namespace gd
