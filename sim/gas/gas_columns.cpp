#include "sim/gas/gas_columns.hpp"

#include <algorithm>

namespace gd::sim {

GasColumns::GasColumns(std::array<int, 3> dims, Communicator comm) : dims_(dims), comm_(comm) {
  pairs_ = (dims_[0] + 1) / 2;
  last_ = std::min(comm_.size(), pairs_) - 1;
}

int GasColumns::begin_of(int rank) const {
  if (rank > last_) return dims_[0];
  const int ranks = last_ + 1;
  return std::min(dims_[0], 2 * static_cast<int>(static_cast<long>(rank) * pairs_ / ranks));
}

int GasColumns::end_of(int rank) const {
  if (rank > last_) return dims_[0];
  return rank == last_ ? dims_[0] : begin_of(rank + 1);
}

void GasColumns::halo(double* x) const {
  if (!divided() || comm_.rank() > last_) return;
  const int nx = dims_[0], b = begin(), e = end();
  const long rows = static_cast<long>(dims_[1]) * dims_[2];
  const auto n = static_cast<std::size_t>(rows);
  send_l_.resize(n);
  send_r_.resize(n);
  recv_l_.resize(n);
  recv_r_.resize(n);
  for (long r = 0; r < rows; ++r) {
    send_l_[static_cast<std::size_t>(r)] = x[r * nx + b];
    send_r_[static_cast<std::size_t>(r)] = x[r * nx + e - 1];
  }
  comm_.shift(send_l_, send_r_, recv_l_, recv_r_, last_);
  for (long r = 0; r < rows; ++r) {
    if (b > 0) x[r * nx + b - 1] = recv_l_[static_cast<std::size_t>(r)];
    if (e < nx) x[r * nx + e] = recv_r_[static_cast<std::size_t>(r)];
  }
}

void GasColumns::share(std::vector<double>& a, int row_length, bool faces_x) const {
  if (!divided()) return;
  const auto L = static_cast<std::size_t>(row_length);
  const std::size_t rows = a.size() / L;
  const auto range = [&](int rank) {
    int b = begin_of(rank), e = end_of(rank);
    if (faces_x && rank == last_) e = dims_[0] + 1;
    return std::array<std::size_t, 2>{static_cast<std::size_t>(b), static_cast<std::size_t>(e)};
  };
  const auto mine = range(comm_.rank());
  std::vector<double> out;
  if (comm_.rank() <= last_) {
    out.reserve(rows * (mine[1] - mine[0]));
    for (std::size_t r = 0; r < rows; ++r)
      out.insert(out.end(), a.begin() + static_cast<long>(r * L + mine[0]),
                 a.begin() + static_cast<long>(r * L + mine[1]));
  }
  const std::vector<double> all = comm_.all_gather(out);
  std::size_t at = 0;
  for (int k = 0; k <= last_; ++k) {
    const auto rg = range(k);
    for (std::size_t r = 0; r < rows; ++r)
      for (std::size_t i = rg[0]; i < rg[1]; ++i) a[r * L + i] = all[at++];
  }
}

double GasColumns::dot(const double* a, const double* b) const {
  const int lo = begin(), hi = end();
  partial_.assign(static_cast<std::size_t>(std::max(0, hi - lo)), 0.0);
  for_own([&](long first, long last) {
    double* p = partial_.data();
    for (long r = first; r < last; ++r) *p++ += a[r] * b[r];
  });
  const std::vector<double> all = comm_.all_gather(partial_);
  double s = 0;
  for (const double v : all) s += v;
  return s;
}

}  // namespace gd::sim
