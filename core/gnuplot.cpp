#include "core/gnuplot.hpp"

#include <sys/wait.h>

#include <cmath>
#include <csignal>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "core/atomic_path.hpp"
#include "core/checked_file.hpp"
#include "core/csv_writer.hpp"
#include "core/error.hpp"
#include "core/io_error.hpp"
#include "core/output_set.hpp"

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

void GnuplotFigure::render_png(const std::filesystem::path& png, OutputSet* outputs) const {
  render(png, false, outputs);
}
void GnuplotFigure::render_svg(const std::filesystem::path& svg, OutputSet* outputs) const {
  render(svg, true, outputs);
}

void GnuplotFigure::render(const std::filesystem::path& png, bool svg, OutputSet* outputs) const {
  AtomicPath out(png, AtomicPath::Kind::File, true, outputs);
  const std::filesystem::path script_file = out.partial().string() + ".gp";
  // The script is ours alone: gone on every path out, a failed write of it included.
  struct RemoveScript {
    const std::filesystem::path& p;
    ~RemoveScript() {
      std::error_code ec;
      std::filesystem::remove(p, ec);
    }
  } remove_script{script_file};
  write_file_checked(script_file, script(out.partial(), svg), png.string());
  const std::string cmd = "gnuplot " + gnuplot_quote(script_file.string()) + " 2>&1";
  std::string messages;
  int status = -1;
  if (FILE* p = ::popen(cmd.c_str(), "r")) {
    char buf[512];
    while (std::fgets(buf, sizeof buf, p)) messages += buf;
    status = ::pclose(p);
  }
  if (status != 0 || !std::filesystem::exists(out.partial())) {
    if (status == 127 * 256 || messages.find("not found") != std::string::npos)
      throw Error(png.string(), "gnuplot not found (install gnuplot-nox)");
    const auto nl = messages.find_last_not_of('\n');
    std::string why = messages.substr(0, nl == std::string::npos ? 0 : nl + 1);
    if (why.empty()) {
      // No words from gnuplot: say how it ended (a Ctrl-C reaches it as SIGINT).
      if (status == -1)
        why = "could not be started";
      else if (WIFSIGNALED(status))
        why = std::string("killed by signal ") + std::to_string(WTERMSIG(status)) +
              (WTERMSIG(status) == SIGINT ? " (interrupted)" : "");
      else if (WIFEXITED(status) && WEXITSTATUS(status) != 0)
        why = "exit status " + std::to_string(WEXITSTATUS(status)) + ", no message";
      else
        why = "it wrote no picture";
    }
    throw Error(png.string(), "gnuplot failed: " + why);
  }
  // gnuplot exits 0 on a full disk with a short file.
  std::error_code sec;
  if (const auto why = diagnose_write_failure(out.partial()); !why.empty())
    throw Error(png.string(), why);
  if (std::filesystem::file_size(out.partial(), sec) < 8 || sec)
    throw Error(png.string(), "gnuplot wrote an empty file");
  sync_file_checked(out.partial(), png.string());
  out.commit();
}

}  // namespace gd
