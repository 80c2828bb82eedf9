#include "sim/render/camera_options.hpp"

#include <iostream>
#include <sstream>

#include "core/cli.hpp"

namespace gd::sim::render {

void add_camera_options(CLI::App* app, CameraCli& c) {
  CameraSettings& k = c.clip.camera;
  app->add_option("--truth", c.clip.truth, "ground truth to write beside the clip (.h5)");
  app->add_option("--scale", k.mm_per_px, "mm per px")->capture_default_str();
  app->add_option("--fps", k.fps, "frame rate [Hz] (the paper's camera: 50)")
      ->capture_default_str();
  app->add_option("--exposure", k.exposure_s, "shutter time [s], centred on each frame")
      ->capture_default_str();
  app->add_option("--substeps", k.substeps,
                  "motion-blur sub-steps per exposure (0: enough for 0.5 px of motion each)")
      ->capture_default_str();
  app->add_option("--size", c.size, "image size W,H [px] (default: the container at --scale)");
  app->add_option("--margin", k.margin_mm, "view beyond the container on each side [mm]")
      ->capture_default_str();
  app->add_option("--layer-depth", k.layer_depth_mm,
                  "beads whose centre lies within this of the front wall are seen [mm]")
      ->capture_default_str();
  app->add_option("--tracers", k.tracer_fraction, "fraction of the bulk drawn as white tracers")
      ->capture_default_str();
  app->add_option("--tracer-seed", k.tracer_seed, "seed of the tracer choice (0: the scenario's)")
      ->capture_default_str();
  app->add_option("--lighting", c.lighting, "front | back")->capture_default_str();
  app->add_option("--gradient", k.sensor.gradient,
                  "illumination change across the image (0.2: ±10 %)")
      ->capture_default_str();
  app->add_option("--gradient-angle", k.sensor.gradient_angle_deg,
                  "direction of the gradient [deg] (0: left to right, 90: top to bottom)")
      ->capture_default_str();
  app->add_option("--noise", k.sensor.noise_sigma, "sensor noise sigma [8-bit counts]")
      ->capture_default_str();
  app->add_option("--noise-seed", k.sensor.seed, "seed of the sensor noise")->capture_default_str();
  app->add_option("--bits", c.bits, "8 or 16 (16: PNG folder or TIFF stack)")
      ->capture_default_str();
  app->add_option("--start", k.t_start, "time of the first frame [s] (default: first snapshot)");
  app->add_option("--end", k.t_end, "no frame after this time [s]");
  app->add_option("--frames", k.max_frames, "at most this many frames");
  app->add_option("--codec", c.clip.codec, "video codec (ffv1, mjpg, mp4v; default by extension)");
}

void finish_camera_options(CameraCli& c) {
  CameraSettings& k = c.clip.camera;
  if (!c.size.empty()) {
    std::istringstream in(c.size);
    int w = 0, h = 0;
    char x = 0;
    // W,H as synthclip's --size; WxH, the old spelling, still works for one release.
    if (!(in >> w >> x >> h) || (x != ',' && x != 'x' && x != 'X') || w <= 0 || h <= 0 ||
        !(in >> std::ws).eof())
      throw UsageError("--size: expected W,H (e.g. 1000,1500), got '" + c.size + "'");
    if (x != ',')
      std::cerr << "sim: note: --size WxH is now W,H (the old form works until the next "
                   "release)\n";
    k.size = {w, h};
  }
  if (c.lighting == "front") {
    k.back_light = false;
    k.look = Appearance::front_light();
  } else if (c.lighting == "back") {
    k.back_light = true;
    k.look = Appearance::back_light();
  } else {
    throw UsageError("--lighting: must be 'front' or 'back', not '" + c.lighting + "'");
  }
  if (c.bits != 8 && c.bits != 16) throw UsageError("--bits: must be 8 or 16");
  k.sensor.depth = c.bits == 16 ? CV_16U : CV_8U;
}

}  // namespace gd::sim::render
