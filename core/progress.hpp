#pragma once
// Progress of long work on stderr: a redrawn bar with rate and ETA on a terminal, one line
// every 10 % otherwise (logs stay short), nothing with --quiet.
#include <chrono>
#include <iosfwd>
#include <string>

namespace gd {

class Progress {
 public:
  // total <= 0: unknown, only the count and rate are shown.
  Progress(std::string label, long total, bool quiet, std::string unit = "frames");
  // For tests: explicit stream and terminal mode.
  Progress(std::string label, long total, bool quiet, std::string unit, std::ostream& out,
           bool terminal);
  ~Progress();
  Progress(const Progress&) = delete;
  Progress& operator=(const Progress&) = delete;

  // advance() throws Interrupted once a signal arrived (core/interrupt.hpp), unless the caller
  // polls interrupt_signal() itself and stops where it can (sim run checkpoints first).
  void let_caller_handle_interrupts() { throws_ = false; }
  void advance(long n = 1);
  void finish();  // prints the final line once

 private:
  void report(bool final);
  using Clock = std::chrono::steady_clock;
  std::string label_, unit_;
  long total_, done_ = 0;
  bool quiet_, terminal_, finished_ = false, throws_ = true;
  int last_decile_ = 0;
  std::ostream& out_;
  Clock::time_point start_, last_draw_;
};

// "1h02m", "3m05s", "12s"
std::string format_duration(double seconds);

}  // namespace gd
