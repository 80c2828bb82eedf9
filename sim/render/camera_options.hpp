#pragma once
// The camera's command-line options, shared by `sim render` and `sim run --render`.
#include <string>

#include <CLI/CLI.hpp>

#include "sim/render/clip_recorder.hpp"

namespace gd::sim::render {

struct CameraCli {
  ClipOptions clip;
  std::string size, lighting = "front";
  int bits = 8;
};

void add_camera_options(CLI::App* app, CameraCli& c);
// Resolves the parsed text options into c.clip (throws gd::UsageError on bad values).
void finish_camera_options(CameraCli& c);

}  // namespace gd::sim::render
