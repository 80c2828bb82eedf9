// `frames`: look at footage the way every granudrop tool will read it — count, size, depth,
// rate, per-frame statistics, a contact sheet — and convert between containers (video, TIFF
// stack, PNG folder).
#include <cmath>
#include <filesystem>
#include <iostream>
#include <sstream>

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

#include "core/atomic_path.hpp"
#include "core/batch_outputs.hpp"
#include "core/calibration.hpp"
#include "core/calibration_options.hpp"
#include "core/checked_file.hpp"
#include "core/cli.hpp"
#include "core/contact_sheet.hpp"
#include "core/csv_writer.hpp"
#include "core/error.hpp"
#include "core/frame_sink_factory.hpp"
#include "core/frame_source.hpp"
#include "core/h5_file.hpp"
#include "core/json_writer.hpp"
#include "core/output_set.hpp"
#include "core/png_codec.hpp"
#include "core/progress.hpp"

namespace {

struct FrameStats {
  std::vector<double> index, time, mean, stddev, min, max;
};

std::string lower_ext(const std::filesystem::path& p) {
  std::string e = p.extension().string();
  for (auto& c : e) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return e;
}

void write_stats(const std::filesystem::path& out, const FrameStats& s,
                 const nlohmann::json& summary, const gd::Provenance& prov) {
  const std::string ext = lower_ext(out);
  if (ext == ".json") {
    gd::write_json(out, summary, prov);
  } else if (ext == ".csv") {
    gd::CsvWriter csv(out, prov,
                      {"frame", "t_s", "mean_counts", "std_counts", "min_counts", "max_counts"});
    for (std::size_t i = 0; i < s.index.size(); ++i)
      csv.row({s.index[i], s.time[i], s.mean[i], s.stddev[i], s.min[i], s.max[i]});
    csv.commit();
  } else if (ext == ".h5" || ext == ".hdf5") {
    gd::H5Writer h5(out, prov);
    h5.write("frame", s.index, "1");
    h5.write("t", s.time, "s");
    h5.write("mean", s.mean, "counts");
    h5.write("std", s.stddev, "counts");
    h5.write("min", s.min, "counts");
    h5.write("max", s.max, "counts");
    h5.attribute("/", "summary", summary.dump());
    h5.commit();
  } else {
    throw gd::Error(out.string(), "unknown output format (use .json, .csv or .h5)");
  }
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"frames: inspect footage as granudrop reads it, or convert it", "frames"};
  gd::CommonOptions common;
  gd::add_common_options(
      app, common,
      "frames clip.avi --scale 0.39 --fps 50 -o stats.csv\n"
      "  frames frames/ --convert clip.avi   (PNG folder -> lossless FFV1 video)\n"
      "  frames clip.avi --sheet look.png    (12 frames with their time stamps)\n"
      "  frames day1.avi day2.avi --each -o out/ --sheet look.png   (out/day1/look.png, ...)");
  gd::CalibrationOptions calib;
  calib.add_to(app);
  std::vector<std::string> inputs;
  std::vector<std::string> outputs;
  std::string convert, codec;
  long first = 0, count = -1, stride = 1;
  std::string sheet;
  int sheet_frames = 12, sheet_columns = 4, sheet_width = 320;
  app.add_option("input", inputs, "video, image folder, pattern (%05d), glob, TIFF stack or images")
      ->required();
  app.add_option("-o,--output", outputs,
                 "per-frame statistics: .json (summary), .csv, .h5; repeatable");
  app.add_option("--convert", convert,
                 "write the frames to a video (.avi/.mkv/.mp4), .tif stack or PNG folder");
  app.add_option("--codec", codec,
                 "video codec for --convert: ffv1 (lossless), mjpg, mp4v (default for .mp4), h264");
  app.add_option("--sheet", sheet,
                 "a contact sheet (.png): evenly spaced frames of the selection with their frame "
                 "index and time");
  app.add_option("--sheet-frames", sheet_frames, "frames on the contact sheet")
      ->check(CLI::Range(1, 400))
      ->capture_default_str();
  app.add_option("--sheet-columns", sheet_columns, "frames in a row of the contact sheet")
      ->check(CLI::Range(1, 50))
      ->capture_default_str();
  app.add_option("--sheet-width", sheet_width,
                 "width of each frame on the contact sheet [px] (never enlarged)")
      ->check(CLI::Range(16, 4096))
      ->capture_default_str();
  app.add_option("--first", first, "first frame index")->check(gd::non_negative_number());
  app.add_option("--count", count, "number of frames (default: all)")->check(gd::positive_number());
  app.add_option("--stride", stride, "take every n-th frame")->check(gd::positive_number());
  bool each = false;
  app.add_flag("--each", each,
               "each input is a separate footage, inspected on its own with its own calibration: "
               "-o names a folder, and each input gets OUT/<name>/summary.json and frames.csv "
               "and the --convert and --sheet files by their names");

  // One footage (or, with --each, one of several): its statistics, conversion and sheet.
  auto inspect = [&](const std::vector<std::string>& ins, const std::vector<std::string>& outs,
                     const std::string& conv, const std::string& sht, const gd::Calibration& cal,
                     bool print_summary) {
    gd::Provenance prov = gd::Provenance::for_tool("frames", argc, argv);
    prov.calibration = cal;
    for (const auto& o : outs)
      if (const auto e = lower_ext(o); e != ".json" && e != ".csv" && e != ".h5" && e != ".hdf5")
        throw gd::Error(o, "unknown output format (use .json, .csv or .h5)");
    // Inputs and outputs are checked before any frame is read; all outputs land together.
    auto set = std::make_shared<gd::OutputSet>("frames");
    prov.outputs = set;
    std::error_code ec;
    for (const auto& in : ins)
      if (std::filesystem::exists(in, ec)) set->add_input(in);
    for (const auto& o : outs) set->declare(o, gd::AtomicPath::Kind::File);
    const bool to_folder =
        !conv.empty() && (conv.back() == '/' || !std::filesystem::path(conv).has_extension());
    const bool to_video =
        !conv.empty() && !to_folder && lower_ext(conv) != ".tif" && lower_ext(conv) != ".tiff";
    if (!sht.empty() && lower_ext(sht) != ".png") throw gd::Error(sht, "a contact sheet is a .png");
    if (!sht.empty()) set->declare(sht, gd::AtomicPath::Kind::File);
    if (!conv.empty())
      set->declare(conv, to_folder ? gd::AtomicPath::Kind::Directory : gd::AtomicPath::Kind::File);
    auto src = gd::open_frames(ins, {prov.calibration.fps});
    if (!prov.calibration.has_fps() && src->fps() > 0) prov.calibration.fps = src->fps();

    std::unique_ptr<gd::FrameSink> sink;
    if (!conv.empty()) {
      // A video needs a frame rate; inventing one would silently change every speed measured on it.
      if (to_video && !prov.calibration.has_fps())
        throw gd::UsageError("--fps: " + src->name() +
                             " carries no frame rate; give --fps to write a video");
      gd::FrameSinkOptions so;
      so.fps = prov.calibration.has_fps() ? prov.calibration.fps : 50.0;
      so.codec = codec;
      so.outputs = set.get();
      sink = gd::create_frame_sink(conv, so);
    }

    FrameStats s;
    const long total =
        src->size() < 0 ? -1 : std::max(0L, (src->size() - first + stride - 1) / stride);
    const long selected = count >= 0 && total >= 0 ? std::min(count, total) : total;
    gd::Progress progress("frames", selected, common.quiet);
    // Without a frame count (a source that cannot tell) the sht shows the first frames.
    const std::vector<long> picks =
        sht.empty() ? std::vector<long>{}
                    : gd::sheet_picks(selected >= 0 ? selected : sheet_frames, sheet_frames);
    std::vector<gd::SheetFrame> tiles;
    long taken = 0;
    while (auto f = src->next()) {
      if (f->index < first || (f->index - first) % stride != 0) continue;
      if (count >= 0 && taken >= count) break;
      cv::Scalar mean, sd;
      double mn = 0, mx = 0;
      cv::meanStdDev(f->image, mean, sd);
      cv::minMaxLoc(f->image, &mn, &mx);
      s.index.push_back(static_cast<double>(f->index));
      s.time.push_back(prov.calibration.time_s(f->index));
      s.mean.push_back(mean[0]);
      s.stddev.push_back(sd[0]);
      s.min.push_back(mn);
      s.max.push_back(mx);
      if (sink) sink->write(f->image);
      if (std::binary_search(picks.begin(), picks.end(), taken))
        tiles.push_back({f->index,
                         prov.calibration.has_fps() ? prov.calibration.time_s(f->index) : -1.0,
                         f->image.clone()});
      ++taken;
      progress.advance();
    }
    progress.finish();
    if (taken == 0) throw gd::Error(src->name(), "no frames selected");

    nlohmann::json summary;
    summary["input"] = src->name();
    summary["frames_in_source"] = src->size();
    summary["frames_read"] = taken;
    summary["width_px"] = src->frame_size().width;
    summary["height_px"] = src->frame_size().height;
    summary["bit_depth"] = src->depth() == CV_16U ? 16 : 8;
    summary["random_access"] = src->random_access();
    summary["source_fps"] = src->fps();
    if (const std::string cam = src->camera_header(); !cam.empty())
      summary["camera"] = nlohmann::json::parse(cam);
    summary["calibration"] = prov.calibration.to_json();
    if (prov.calibration.has_scale())
      summary["field_of_view_mm"] = {prov.calibration.length_mm(src->frame_size().width),
                                     prov.calibration.length_mm(src->frame_size().height)};
    for (const auto& o : outs) write_stats(o, s, summary, prov);
    if (!sht.empty()) {
      std::ostringstream title;
      title << src->name() << "   " << src->frame_size().width << " x " << src->frame_size().height
            << " px, " << taken << " frames"
            << (prov.calibration.has_fps()
                    ? " at " + gd::format_number(prov.calibration.fps) + " fps"
                    : std::string(", no frame rate"));
      const cv::Mat pic = gd::render_contact_sheet(tiles, sheet_columns, sheet_width, title.str());
      const std::vector<std::uint8_t> png = gd::encode_png(pic, sht);
      gd::AtomicPath out(sht, gd::AtomicPath::Kind::File, false, set.get());
      gd::write_file_checked(
          out.partial(), std::string_view(reinterpret_cast<const char*>(png.data()), png.size()),
          sht);
      out.commit();
    }
    if (sink) sink->commit();
    set->commit();
    if (outs.empty() && print_summary) std::cout << summary.dump(2) << "\n";
  };
  return gd::run_cli("frames", app, argc, argv, [&] {
    if (!each) {
      inspect(inputs, outputs, convert, sheet, calib.resolve(inputs.empty() ? "" : inputs.front()),
              true);
      return;
    }
    // Separate experiments: -o names a folder with one folder per input, holding its
    // summary.json and frames.csv and the --convert and --sheet files by their names.
    if (outputs.size() != 1) throw gd::UsageError("--each: give one output folder with -o");
    namespace fs = std::filesystem;
    if (fs::path(outputs.front()).has_extension())
      throw gd::UsageError("--each: -o names a folder, not a file: " + outputs.front());
    auto inside = [](const std::string& dir, const std::string& file) {
      return file.empty() ? file : (fs::path(dir) / fs::path(file).filename()).string();
    };
    gd::run_each(
        "frames", inputs, outputs.front(), [&](const std::string& in, const std::string& f) {
          std::error_code ec;
          const bool made = fs::create_directories(f, ec);
          if (ec) throw gd::Error(f, "cannot make the output folder: " + ec.message());
          try {
            inspect(
                {in},
                {(fs::path(f) / "summary.json").string(), (fs::path(f) / "frames.csv").string()},
                inside(f, convert), inside(f, sheet), calib.resolve(in), false);
          } catch (...) {
            if (made && fs::is_empty(f, ec)) fs::remove(f, ec);
            throw;
          }
        });
  });
}
