// The camera's cost per frame on the paper bed (II.B: 470k beads, 400 mm wide, 480 mm deep,
// 10 mm thick) at 1024×1536 px (0.39 mm/px): bead positions in memory, a jittered hexagonal
// packing in six layers with a 50 mm droplet of 1.1 mm beads. Times, per thread count (median
// of the repeats): drawing one instant and exposing it (the frame with the lab camera's defaults,
// one blur sub-step), the ground truth of a frame (id image, mask, binned velocity, edges), and
// the lossless FFV1 encoding of a frame. Prints `render frames_per_s=<n> threads=<t>` lines.
#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <random>

#include <CLI/CLI.hpp>

#include "core/frame_sink_factory.hpp"
#include "sim/render/frame_renderer.hpp"
#include "sim/render/ground_truth.hpp"

namespace {

using namespace gd::sim::render;

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

struct Bed {
  std::vector<double> radius, xyz;
  std::vector<std::int32_t> type;
};

Bed paper_bed() {
  Bed b;
  const double d = 1.7e-3, W = 0.4, H = 0.48, T = 0.01, dd = 1.1e-3;
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> j(-0.03 * d, 0.03 * d);
  const double xc = 0.2, y0 = 0.43, D = 0.05;
  for (double z = d / 2; z <= T - d / 2 + 1e-9; z += 0.86 * d)
    for (int row = 0; row * d * std::sqrt(3.0) / 2 < H - d / 2; ++row) {
      const double y = d / 2 + row * d * std::sqrt(3.0) / 2;
      for (double x = d / 2 + (row % 2) * d / 2; x < W - d / 2; x += d) {
        const bool drop = std::abs(x - xc) < D / 2 && y > y0 - D && y < y0;
        b.radius.push_back(drop ? dd / 2 : d / 2);
        b.type.push_back(drop ? 1 : 0);
        b.xyz.insert(b.xyz.end(), {x + j(rng), y + j(rng), z});
      }
    }
  return b;
}

double cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

// Median wall time per call; `cpu` receives the median process CPU time per call (all threads),
// which a loaded machine inflates far less than the wall time.
template <class F>
double time_per_call(F&& f, int reps, double* cpu = nullptr) {
  std::vector<double> t, c;
  for (int r = 0; r < reps; ++r) {
    const double c0 = cpu_seconds();
    const auto t0 = std::chrono::steady_clock::now();
    f();
    t.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    c.push_back(cpu_seconds() - c0);
  }
  if (cpu) *cpu = median(c);
  return median(t);
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"bench_sim_render: the camera's frames per second on the paper bed"};
  int reps = 15, max_threads = 2;
  app.add_option("--repeats", reps, "timed frames per measurement (median)");
  app.add_option("--threads", max_threads, "largest thread count");
  bool render_only = false;
  app.add_flag("--render-only", render_only, "time only drawing and exposing (for profiling)");
  CLI11_PARSE(app, argc, argv);

  const Bed bed = paper_bed();
  CameraSettings c;  // the lab camera's defaults
  c.size = {1024, 1536};
  gd::sim::Box box{0.4, 0.6, 0.01};
  const auto kinds = assign_kinds(bed.type, 1, c.tracer_fraction, 1);
  const FrameRenderer r(c, box, bed.radius, kinds);
  std::size_t seen = 0;
  for (std::size_t i = 0; i < bed.radius.size(); ++i) seen += bed.xyz[3 * i + 2] <= r.layer_depth();
  std::printf("paper_bed particles=%zu in_camera_layer=%zu image=%dx%d\n", bed.radius.size(), seen,
              r.view().size().width, r.view().size().height);
  TruthBuilder tb(r, TruthSettings::from_tools());
  cv::Mat img, ids, frame_out;
  const auto tmp = std::filesystem::temp_directory_path() / "gd_render_bench.avi";
  for (int th = 1; th <= max_threads; ++th) {
    omp_set_num_threads(th);
    long frame = 0;
    double cpu_frame = 0;
    const double t_frame = time_per_call(
        [&] {
          r.draw(img, bed.xyz, 1e-4 * static_cast<double>(frame % 7));
          gd::expose(img, c.sensor, static_cast<std::uint64_t>(frame++), frame_out);
        },
        reps, &cpu_frame);
    if (render_only) {
      std::printf("render frames_per_s=%.1f threads=%d (draw+expose %.2f ms)\n", 1.0 / t_frame, th,
                  1e3 * t_frame);
      continue;
    }
    const double t_truth = time_per_call(
        [&] {
          r.ids(ids, bed.xyz, 0.0);
          const auto f = tb.build(0, 0.0, 0.0, ids, bed.xyz, bed.xyz, 0.0);
        },
        std::max(3, reps / 3));
    r.draw(img, bed.xyz, 0.0);
    const cv::Mat out = gd::expose(img, c.sensor, 0);
    double t_encode = 0;
    {
      auto sink = gd::create_frame_sink(tmp, {});
      t_encode = time_per_call([&] { sink->write(out); }, std::max(3, reps / 3));
    }
    std::filesystem::remove(tmp);
    std::printf("render frames_per_s=%.1f threads=%d (draw+expose %.2f ms wall, %.2f ms cpu)\n",
                1.0 / t_frame, th, 1e3 * t_frame, 1e3 * cpu_frame);
    std::printf("truth frames_per_s=%.1f threads=%d (%.2f ms)\n", 1.0 / t_truth, th, 1e3 * t_truth);
    std::printf("ffv1_encode frames_per_s=%.1f threads=%d (%.2f ms)\n", 1.0 / t_encode, th,
                1e3 * t_encode);
  }
  return 0;
}
