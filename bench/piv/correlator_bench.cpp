// One window pair through FftCorrelator::load + correlate + find_peak, per window size: the
// kernel that dominates a PIV pass. Reports CPU time, which the shared machine disturbs less
// than wall time.
#include <benchmark/benchmark.h>

#include <opencv2/core.hpp>

#include "piv/correlation_peak.hpp"
#include "piv/fft_correlator.hpp"

namespace {

void BM_Correlate(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  gd::piv::FftCorrelator c(n, gd::piv::CorrelationMode::Linear);
  auto ws = c.workspace();
  cv::Mat a(2 * n, 2 * n, CV_32F), b(2 * n, 2 * n, CV_32F);
  cv::randu(a, 0, 255);
  cv::randu(b, 0, 255);
  gd::piv::PeakOptions po;
  for (auto _ : state) {
    const double sa = c.load(ws, 0, a, 0, 0), sb = c.load(ws, 1, b, 3, 2);
    c.correlate(ws, sa, sb);
    benchmark::DoNotOptimize(gd::piv::find_peak(c, ws, po));
  }
  state.counters["fft_px"] = c.padded();
}
BENCHMARK(BM_Correlate)->Arg(16)->Arg(32)->Arg(64)->Arg(128);

}  // namespace

BENCHMARK_MAIN();
