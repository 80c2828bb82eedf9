#pragma once
// The frame sink a path asks for: the PNG sequence and TIFF stack written here, video through
// the plugin (core/video_backend.hpp), which implements FrameSink itself.
#include <filesystem>
#include <memory>

#include "core/frame_sink.hpp"

namespace gd {

// Chooses the kind from the path: no extension or a trailing '/' = PNG sequence folder
// (frame_00000.png ...), .tif/.tiff = TIFF stack, anything else = video.
std::unique_ptr<FrameSink> create_frame_sink(const std::filesystem::path& path,
                                             const FrameSinkOptions& = {});

}  // namespace gd
