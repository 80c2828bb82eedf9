#include "core/progress.hpp"

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <iostream>
#include <sstream>

#include "core/interrupt.hpp"

namespace gd {

std::string format_duration(double s) {
  if (!std::isfinite(s) || s < 0) return "?";
  const long t = std::lround(s);
  char buf[32];
  if (t >= 3600)
    std::snprintf(buf, sizeof buf, "%ldh%02ldm", t / 3600, (t / 60) % 60);
  else if (t >= 60)
    std::snprintf(buf, sizeof buf, "%ldm%02lds", t / 60, t % 60);
  else
    std::snprintf(buf, sizeof buf, "%lds", t);
  return buf;
}

Progress::Progress(std::string label, long total, bool quiet, std::string unit)
    : Progress(std::move(label), total, quiet, std::move(unit), std::cerr,
               isatty(STDERR_FILENO) != 0) {}

Progress::Progress(std::string label, long total, bool quiet, std::string unit, std::ostream& out,
                   bool terminal)
    : label_(std::move(label)),
      unit_(std::move(unit)),
      total_(total),
      quiet_(quiet),
      terminal_(terminal),
      out_(out),
      start_(Clock::now()),
      last_draw_(start_) {}

Progress::~Progress() {
  // An exception unwinding through us: leave the terminal line clean, print nothing more.
  if (!quiet_ && terminal_ && !finished_ && done_ > 0) out_ << '\n' << std::flush;
}

void Progress::advance(long n) {
  if (throws_) throw_if_interrupted();
  done_ += n;
  if (quiet_) return;
  const auto now = Clock::now();
  if (terminal_) {
    if (now - last_draw_ > std::chrono::milliseconds(100)) {
      last_draw_ = now;
      report(false);
    }
  } else if (total_ > 0) {
    const int decile = static_cast<int>(10 * done_ / total_);
    if (decile > last_decile_ && done_ < total_) {
      last_decile_ = decile;
      report(false);
    }
  }
}

void Progress::finish() {
  if (finished_) return;
  finished_ = true;
  if (!quiet_) report(true);
}

void Progress::report(bool final) {
  const double elapsed = std::chrono::duration<double>(Clock::now() - start_).count();
  const double rate = elapsed > 0 ? done_ / elapsed : 0.0;
  // Built with a stream: GCC 12 warns falsely (-Wrestrict) on chains of std::string '+'.
  std::ostringstream line;
  line << label_ << ": ";
  char rate_text[48];
  std::snprintf(rate_text, sizeof rate_text, "%.3g %s/s", rate, unit_.c_str());
  if (total_ > 0) {
    const double frac = std::min(1.0, static_cast<double>(done_) / total_);
    if (terminal_) {
      constexpr int kWidth = 30;
      const int filled = static_cast<int>(frac * kWidth);
      line << '[' << std::string(filled, '#') << std::string(kWidth - filled, '.') << "] ";
    }
    line << std::lround(100 * frac) << "% (" << done_ << '/' << total_ << ") " << rate_text;
    if (final)
      line << ", took " << format_duration(elapsed);
    else
      line << ", ETA " << format_duration(rate > 0 ? (total_ - done_) / rate : NAN);
  } else {
    line << done_ << ' ' << unit_ << ", " << rate_text;
    if (final) line << ", took " << format_duration(elapsed);
  }
  if (terminal_)
    out_ << '\r' << line.str() << "\033[K" << (final ? "\n" : "") << std::flush;
  else
    out_ << line.str() << '\n' << std::flush;
}

}  // namespace gd
