#pragma once
#include "core/video_plugin_api.hpp"

namespace gd {

// The video plugin's functions, loading gd_video.so on first use. Looked up, in order:
// $GD_VIDEO_PLUGIN, <executable's folder>/../lib/gd_video.so, the build tree's copy.
// Error when none loads (the message says where it looked and why).
const VideoBackend& video_backend();

}  // namespace gd
