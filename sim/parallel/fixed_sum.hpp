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
  // Adds v in quanta to acc; false (and nothing added) when v or the sum is out of range (a
  // signed overflow is checked, never let happen: it is undefined behaviour).
  static bool quanta(double v, double inv_quantum, std::int64_t& acc) {
    const double q = v * inv_quantum;
    if (!(std::abs(q) < 0x1p62)) return false;
    return add_checked(acc, std::llrint(q));
  }
  static bool add_checked(std::int64_t& acc, std::int64_t t) {
    std::int64_t r = 0;
    if (__builtin_add_overflow(acc, t, &r)) return false;
    acc = r;
    return true;
  }

 public:
  // One thread's share of the sum (partial(), then merge()). It records an out-of-range term
  // instead of throwing, since an exception must not leave an OpenMP region: total() throws.
  class Partial {
   public:
    void add(std::size_t k, double v) {
      if (!quanta(v, inv_quantum_, acc_[k])) out_of_range_ = true;
    }

   private:
    friend class FixedSum;
    Partial(std::size_t n, double inv_quantum) : acc_(n, 0), inv_quantum_(inv_quantum) {}
    std::vector<std::int64_t> acc_;
    double inv_quantum_;
    bool out_of_range_ = false;
  };

  // `bound`: the largest |total| expected; the quantum is bound / 2^62.
  // A term is rounded to the nearest multiple (llrint, the default rounding mode) of v times
  // 1/quantum, a multiplication where a division would cost several times as much.
  FixedSum(std::size_t n, double bound, std::string what)
      : acc_(n, 0),
        quantum_(bound / 0x1p62),
        inv_quantum_(0x1p62 / bound),
        what_(std::move(what)) {}
  double quantum() const { return quantum_; }
  void add(std::size_t k, double v) {
    if (!quanta(v, inv_quantum_, acc_[k])) throw std::range_error(what_ + ": a term out of range");
  }
  Partial partial() const { return Partial(acc_.size(), inv_quantum_); }
  // Not thread-safe: merge the threads' partials one at a time (in any order, the integer sum
  // does not depend on it).
  void merge(const Partial& p) {
    out_of_range_ = out_of_range_ || p.out_of_range_;
    for (std::size_t k = 0; k < acc_.size(); ++k)
      if (!add_checked(acc_[k], p.acc_[k])) out_of_range_ = true;
  }
  // The totals over all ranks.
  std::vector<double> total(const Communicator& comm) {
    if (out_of_range_) throw std::range_error(what_ + ": a term out of range");
    comm.sum_in_place(acc_);
    std::vector<double> out(acc_.size());
    for (std::size_t k = 0; k < acc_.size(); ++k) {
      // Beyond 2^62 in magnitude the sum left the range its quantum was chosen for.
      if (acc_[k] > (std::int64_t{1} << 62) || acc_[k] < -(std::int64_t{1} << 62))
        throw std::range_error(what_ + ": a sum out of range");
      out[k] = static_cast<double>(acc_[k]) * quantum_;
    }
    return out;
  }

 private:
  std::vector<std::int64_t> acc_;
  double quantum_, inv_quantum_;
  std::string what_;
  bool out_of_range_ = false;
};

}  // namespace gd::sim
