#pragma once
// Reproducible sums of doubles over particles and ranks: each term is rounded to a multiple of
// a fixed quantum and the multiples are added as 64-bit integers, which is associative, so the
// totals are the same bits for any order, thread count or rank count (docs/parallel.md). The
// gas coupling's particle→cell sums use it with quanta far below the solver's tolerance.
#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "sim/parallel/communicator.hpp"

namespace gd::sim {

class FixedSum {
 public:
  // `bound`: the largest |total| expected; the quantum is bound / 2^62.
  FixedSum(std::size_t n, double bound, std::string what)
      : acc_(n, 0), quantum_(bound / 0x1p62), what_(std::move(what)) {}
  double quantum() const { return quantum_; }
  void add(std::size_t k, double v) {
    const double q = std::nearbyint(v / quantum_);
    if (!(std::abs(q) < 0x1p62)) throw std::range_error(what_ + ": a term out of range");
    acc_[k] += static_cast<std::int64_t>(q);
  }
  // The totals over all ranks.
  std::vector<double> total(const Communicator& comm) {
    comm.sum_in_place(acc_);
    std::vector<double> out(acc_.size());
    for (std::size_t k = 0; k < acc_.size(); ++k) {
      // Beyond 2^62 in magnitude the int64 sum may have wrapped.
      if (acc_[k] > (std::int64_t{1} << 62) || acc_[k] < -(std::int64_t{1} << 62))
        throw std::range_error(what_ + ": a sum out of range");
      out[k] = static_cast<double>(acc_[k]) * quantum_;
    }
    return out;
  }

 private:
  std::vector<std::int64_t> acc_;
  double quantum_;
  std::string what_;
};

}  // namespace gd::sim
