#pragma once
// Plots through gnuplot (docs/architecture.md names it): a script with inline data blocks, rendered
// to PNG with the pngcairo terminal, atomically.
#include <filesystem>
#include <span>
#include <string>
#include <vector>

namespace gd {

class OutputSet;

class GnuplotFigure {
 public:
  GnuplotFigure(int width_px = 900, int height_px = 600);
  // An inline data block `$name` with equal-length columns; NaN rows become gaps.
  void data(const std::string& name, const std::vector<std::span<const double>>& columns);
  // A gnuplot command line (set ..., plot ...). Data blocks are referred to as $name.
  GnuplotFigure& operator<<(const std::string& command);
  // Runs gnuplot; errors name the output file and carry gnuplot's message.
  // `outputs`: the run's output set, to commit with the others (core/output_set.hpp).
  void render_png(const std::filesystem::path& png, OutputSet* outputs = nullptr) const;
  // The same figure as SVG (gnuplot's svg terminal), for reports that scale.
  void render_svg(const std::filesystem::path& svg, OutputSet* outputs = nullptr) const;
  std::string script(const std::filesystem::path& output, bool svg = false) const;

 private:
  void render(const std::filesystem::path& out, bool svg, OutputSet* outputs) const;
  int width_, height_;
  std::string data_, commands_;
};

// Quotes a string for use inside a gnuplot script (titles, labels, file names).
std::string gnuplot_quote(const std::string& s);

}  // namespace gd
