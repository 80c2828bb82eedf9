// Entry point of gd_video.so: a C symbol returning the backend's function table.
#include "core/video_plugin_api.hpp"

extern "C" __attribute__((visibility("default"))) const gd::VideoBackend* gd_video_backend_v2() {
  static constexpr gd::VideoBackend backend{gd::kVideoBackendAbi, &gd::video::open_video_source,
                                            &gd::video::create_video_sink,
                                            &gd::video::read_image_file};
  return &backend;
}
