#include "core/gnuplot.hpp"

#include <sys/wait.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "core/atomic_path.hpp"
#include "core/csv_writer.hpp"
#include "core/error.hpp"

namespace gd {

GnuplotFigure::GnuplotFigure(int w, int h) : width_(w), height_(h) {}

std::string gnuplot_quote(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out + "\"";
}

void GnuplotFigure::data(const std::string& name,
                         const std::vector<std::span<const double>>& cols) {
  std::ostringstream s;
  s << "$" << name << " << EOD\n";
  const std::size_t n = cols.empty() ? 0 : cols.front().size();
  for (std::size_t i = 0; i < n; ++i) {
    bool gap = false;
    for (const auto& c : cols) gap = gap || i >= c.size() || !std::isfinite(c[i]);
    if (gap) {
      s << "\n";  // a blank line breaks a line plot, like a missing value
      continue;
    }
    for (std::size_t k = 0; k < cols.size(); ++k) s << (k ? " " : "") << format_number(cols[k][i]);
    s << "\n";
  }
  s << "EOD\n";
  data_ += s.str();
}

GnuplotFigure& GnuplotFigure::operator<<(const std::string& command) {
  commands_ += command + "\n";
  return *this;
}

std::string GnuplotFigure::script(const std::filesystem::path& output, bool svg) const {
  std::ostringstream s;
  if (svg)
    s << "set terminal svg size " << width_ << "," << height_
      << " enhanced font 'Sans,11' background rgb 'white'\n";
  else
    s << "set terminal pngcairo size " << width_ << "," << height_ << " enhanced font 'Sans,11'\n";
  s << "set output " << gnuplot_quote(output.string()) << "\n"
    << data_ << commands_ << "unset output\n";
  return s.str();
}

void GnuplotFigure::render_png(const std::filesystem::path& png) const {
  render(png, false);
}
void GnuplotFigure::render_svg(const std::filesystem::path& svg) const {
  render(svg, true);
}

void GnuplotFigure::render(const std::filesystem::path& png, bool svg) const {
  AtomicPath out(png, AtomicPath::Kind::File, true);
  const std::filesystem::path script_file = out.partial().string() + ".gp";
  {
    std::ofstream f(script_file);
    if (!f) throw Error(png.string(), "cannot write the gnuplot script");
    f << script(out.partial(), svg);
  }
  const std::string cmd = "gnuplot " + gnuplot_quote(script_file.string()) + " 2>&1";
  std::string messages;
  int status = -1;
  if (FILE* p = ::popen(cmd.c_str(), "r")) {
    char buf[512];
    while (std::fgets(buf, sizeof buf, p)) messages += buf;
    status = ::pclose(p);
  }
  std::error_code ec;
  std::filesystem::remove(script_file, ec);
  if (status != 0 || !std::filesystem::exists(out.partial())) {
    if (status == 127 * 256 || messages.find("not found") != std::string::npos)
      throw Error(png.string(), "gnuplot not found (install gnuplot-nox)");
    const auto nl = messages.find_last_not_of('\n');
    throw Error(png.string(),
                "gnuplot failed: " + messages.substr(0, nl == std::string::npos ? 0 : nl + 1));
  }
  out.commit();
}

}  // namespace gd
