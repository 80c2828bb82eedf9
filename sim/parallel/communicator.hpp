#pragma once
// The one place the simulator talks MPI (docs/architecture.md, Layout: parallel). A
// Communicator is either the serial one-rank world (every operation is a copy or a no-op, no MPI
// call at all) or MPI_COMM_WORLD of a run started by a launcher (mpirun, srun). The DEM code
// sees ranks, reductions and byte exchanges only; <mpi.h> stays in communicator.cpp.
#include <cstdint>
#include <cstring>
#include <type_traits>
#include <vector>

namespace gd::sim {

class Communicator {
 public:
  // The serial world: rank 0 of 1.
  Communicator() = default;
  // MPI_COMM_WORLD; MpiSession must be alive.
  static Communicator world();

  int rank() const { return rank_; }
  int size() const { return size_; }
  bool parallel() const { return size_ > 1; }
  bool root() const { return rank_ == 0; }

  double max(double v) const;
  std::int64_t sum(std::int64_t v) const;
  double sum(double v) const;  // order-dependent: diagnostics only
  bool any(bool v) const;
  // Element-wise exact integer sums (reproducible whatever the rank count).
  void sum_in_place(std::vector<std::int64_t>& v) const;
  // Element-wise double sums: exact only where at most one rank holds a non-zero (as when each
  // rank fills the entries of its own particles).
  void sum_in_place(std::vector<double>& v) const;
  void barrier() const;

  // All-to-all of trivially copyable items: send[r] goes to rank r; returns what each rank sent
  // here, indexed by source.
  template <class T>
  std::vector<std::vector<T>> exchange(const std::vector<std::vector<T>>& send) const {
    return from_bytes<T>(exchange_bytes(to_bytes(send)));
  }
  // The same when each rank knows how many items every other rank sends it (recv_count[r]):
  // point-to-point messages with the ranks that send or receive anything, no collective, so
  // its cost follows the number of neighbours, not of ranks (the ghost refresh of every step).
  template <class T>
  std::vector<std::vector<T>> exchange_known(const std::vector<std::vector<T>>& send,
                                             const std::vector<std::size_t>& recv_count) const {
    std::vector<std::size_t> recv_bytes(recv_count.size());
    for (std::size_t r = 0; r < recv_count.size(); ++r) recv_bytes[r] = recv_count[r] * sizeof(T);
    return from_bytes<T>(exchange_bytes_known(to_bytes(send), recv_bytes));
  }
  // Every rank's doubles, concatenated in rank order, on every rank.
  std::vector<double> all_gather(const std::vector<double>& v) const;
  // The exchange with the ranks on either side (rank − 1 and rank + 1, none past the ends or
  // past `last`): sends to_left and to_right, receives into from_left and from_right, which
  // the caller has sized to what the neighbours send.
  void shift(const std::vector<double>& to_left, const std::vector<double>& to_right,
             std::vector<double>& from_left, std::vector<double>& from_right, int last) const;
  // Rank 0's v, on every rank.
  template <class T>
  void broadcast(std::vector<T>& v) const {
    static_assert(std::is_trivially_copyable_v<T>);
    if (!parallel()) return;
    std::vector<char> b(v.size() * sizeof(T));
    if (!v.empty()) std::memcpy(b.data(), v.data(), b.size());
    broadcast_bytes(b);
    v.resize(b.size() / sizeof(T));
    if (!v.empty()) std::memcpy(v.data(), b.data(), b.size());
  }
  // Every rank's items, concatenated in rank order, on rank 0 (empty elsewhere).
  template <class T>
  std::vector<T> gather(const std::vector<T>& v) const {
    static_assert(std::is_trivially_copyable_v<T>);
    std::vector<char> b(v.size() * sizeof(T));
    if (!v.empty()) std::memcpy(b.data(), v.data(), b.size());
    const std::vector<char> all = gather_bytes(b);
    std::vector<T> out(all.size() / sizeof(T));
    if (!out.empty()) std::memcpy(out.data(), all.data(), all.size());
    return out;
  }

 private:
  Communicator(int rank, int size) : rank_(rank), size_(size) {}
  template <class T>
  static std::vector<std::vector<char>> to_bytes(const std::vector<std::vector<T>>& items) {
    static_assert(std::is_trivially_copyable_v<T>);
    std::vector<std::vector<char>> bytes(items.size());
    for (std::size_t r = 0; r < items.size(); ++r) {
      bytes[r].resize(items[r].size() * sizeof(T));
      if (!items[r].empty()) std::memcpy(bytes[r].data(), items[r].data(), bytes[r].size());
    }
    return bytes;
  }
  template <class T>
  static std::vector<std::vector<T>> from_bytes(const std::vector<std::vector<char>>& bytes) {
    std::vector<std::vector<T>> out(bytes.size());
    for (std::size_t r = 0; r < bytes.size(); ++r) {
      out[r].resize(bytes[r].size() / sizeof(T));
      if (!out[r].empty()) std::memcpy(out[r].data(), bytes[r].data(), bytes[r].size());
    }
    return out;
  }
  std::vector<std::vector<char>> exchange_bytes(const std::vector<std::vector<char>>& send) const;
  std::vector<std::vector<char>> exchange_bytes_known(const std::vector<std::vector<char>>& send,
                                                      const std::vector<std::size_t>& recv) const;
  std::vector<char> gather_bytes(const std::vector<char>& v) const;
  void broadcast_bytes(std::vector<char>& v) const;
  int rank_ = 0, size_ = 1;
};

// MPI_Init / MPI_Finalize for the lifetime of `sim run`. MPI is started only when a launcher
// started this process (launched_by_mpi()): a plain `sim run` stays a serial one-rank world and
// pays nothing (an Open MPI singleton start costs about half a second).
class MpiSession {
 public:
  MpiSession();
  ~MpiSession();
  MpiSession(const MpiSession&) = delete;
  MpiSession& operator=(const MpiSession&) = delete;
  bool active() const { return active_; }
  Communicator communicator() const { return active_ ? Communicator::world() : Communicator{}; }
  // Ends every rank after an error on one of them (the others may wait in a collective).
  void abort(int code) const;
  static bool launched_by_mpi();

 private:
  bool active_ = false;
};

}  // namespace gd::sim
