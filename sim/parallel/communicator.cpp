#include "sim/parallel/communicator.hpp"

#include <mpi.h>

#include <cstdlib>
#include <limits>
#include <stdexcept>
#include <string>

namespace gd::sim {

namespace {

void check(int rc, const char* what) {
  if (rc != MPI_SUCCESS) throw std::runtime_error(std::string("MPI: ") + what + " failed");
}

int to_int(std::size_t n) {
  if (n > static_cast<std::size_t>(std::numeric_limits<int>::max()))
    throw std::runtime_error("MPI: a message over 2 GiB");
  return static_cast<int>(n);
}

}  // namespace

Communicator Communicator::world() {
  int r = 0, s = 1;
  check(MPI_Comm_rank(MPI_COMM_WORLD, &r), "MPI_Comm_rank");
  check(MPI_Comm_size(MPI_COMM_WORLD, &s), "MPI_Comm_size");
  return {r, s};
}

double Communicator::max(double v) const {
  if (!parallel()) return v;
  double out = v;
  check(MPI_Allreduce(&v, &out, 1, MPI_DOUBLE, MPI_MAX, MPI_COMM_WORLD), "MPI_Allreduce");
  return out;
}

std::int64_t Communicator::sum(std::int64_t v) const {
  if (!parallel()) return v;
  std::int64_t out = v;
  check(MPI_Allreduce(&v, &out, 1, MPI_INT64_T, MPI_SUM, MPI_COMM_WORLD), "MPI_Allreduce");
  return out;
}

double Communicator::sum(double v) const {
  if (!parallel()) return v;
  double out = v;
  check(MPI_Allreduce(&v, &out, 1, MPI_DOUBLE, MPI_SUM, MPI_COMM_WORLD), "MPI_Allreduce");
  return out;
}

bool Communicator::any(bool v) const {
  if (!parallel()) return v;
  int in = v ? 1 : 0, out = 0;
  check(MPI_Allreduce(&in, &out, 1, MPI_INT, MPI_LOR, MPI_COMM_WORLD), "MPI_Allreduce");
  return out != 0;
}

void Communicator::sum_in_place(std::vector<std::int64_t>& v) const {
  if (!parallel() || v.empty()) return;
  check(
      MPI_Allreduce(MPI_IN_PLACE, v.data(), to_int(v.size()), MPI_INT64_T, MPI_SUM, MPI_COMM_WORLD),
      "MPI_Allreduce");
}

void Communicator::sum_in_place(std::vector<double>& v) const {
  if (!parallel() || v.empty()) return;
  check(
      MPI_Allreduce(MPI_IN_PLACE, v.data(), to_int(v.size()), MPI_DOUBLE, MPI_SUM, MPI_COMM_WORLD),
      "MPI_Allreduce");
}

void Communicator::barrier() const {
  if (parallel()) check(MPI_Barrier(MPI_COMM_WORLD), "MPI_Barrier");
}

std::vector<std::vector<char>> Communicator::exchange_bytes(
    const std::vector<std::vector<char>>& send) const {
  const auto n = static_cast<std::size_t>(size_);
  if (send.size() != n) throw std::logic_error("Communicator::exchange: one buffer per rank");
  if (!parallel()) return send;
  std::vector<int> scount(n), sdispl(n), rcount(n), rdispl(n);
  for (std::size_t r = 0; r < n; ++r) scount[r] = to_int(send[r].size());
  check(MPI_Alltoall(scount.data(), 1, MPI_INT, rcount.data(), 1, MPI_INT, MPI_COMM_WORLD),
        "MPI_Alltoall");
  std::size_t stot = 0, rtot = 0;
  for (std::size_t r = 0; r < n; ++r) {
    sdispl[r] = to_int(stot);
    rdispl[r] = to_int(rtot);
    stot += send[r].size();
    rtot += static_cast<std::size_t>(rcount[r]);
  }
  std::vector<char> sbuf(stot), rbuf(rtot);
  for (std::size_t r = 0; r < n; ++r)
    std::copy(send[r].begin(), send[r].end(), sbuf.begin() + sdispl[r]);
  check(MPI_Alltoallv(sbuf.data(), scount.data(), sdispl.data(), MPI_BYTE, rbuf.data(),
                      rcount.data(), rdispl.data(), MPI_BYTE, MPI_COMM_WORLD),
        "MPI_Alltoallv");
  std::vector<std::vector<char>> out(n);
  for (std::size_t r = 0; r < n; ++r)
    out[r].assign(rbuf.begin() + rdispl[r], rbuf.begin() + rdispl[r] + rcount[r]);
  return out;
}

std::vector<std::vector<char>> Communicator::exchange_bytes_known(
    const std::vector<std::vector<char>>& send, const std::vector<std::size_t>& recv) const {
  const auto n = static_cast<std::size_t>(size_);
  if (send.size() != n || recv.size() != n)
    throw std::logic_error("Communicator::exchange_known: one buffer and one count per rank");
  if (!parallel()) return send;
  std::vector<std::vector<char>> out(n);
  std::vector<MPI_Request> req;
  req.reserve(2 * n);
  for (std::size_t r = 0; r < n; ++r) {
    if (recv[r] == 0) continue;
    out[r].resize(recv[r]);
    req.emplace_back();
    check(MPI_Irecv(out[r].data(), to_int(recv[r]), MPI_BYTE, static_cast<int>(r), 73,
                    MPI_COMM_WORLD, &req.back()),
          "MPI_Irecv");
  }
  for (std::size_t r = 0; r < n; ++r) {
    if (send[r].empty()) continue;
    req.emplace_back();
    check(MPI_Isend(send[r].data(), to_int(send[r].size()), MPI_BYTE, static_cast<int>(r), 73,
                    MPI_COMM_WORLD, &req.back()),
          "MPI_Isend");
  }
  check(MPI_Waitall(static_cast<int>(req.size()), req.data(), MPI_STATUSES_IGNORE), "MPI_Waitall");
  return out;
}

std::vector<char> Communicator::gather_bytes(const std::vector<char>& v) const {
  if (!parallel()) return v;
  const auto n = static_cast<std::size_t>(size_);
  int mine = to_int(v.size());
  std::vector<int> count(n), displ(n);
  check(MPI_Gather(&mine, 1, MPI_INT, count.data(), 1, MPI_INT, 0, MPI_COMM_WORLD), "MPI_Gather");
  std::size_t tot = 0;
  for (std::size_t r = 0; r < n; ++r) {
    displ[r] = to_int(tot);
    tot += static_cast<std::size_t>(count[r]);
  }
  std::vector<char> out(root() ? tot : 0);
  check(MPI_Gatherv(v.data(), mine, MPI_BYTE, out.data(), count.data(), displ.data(), MPI_BYTE, 0,
                    MPI_COMM_WORLD),
        "MPI_Gatherv");
  return out;
}

std::vector<double> Communicator::all_gather(const std::vector<double>& v) const {
  if (!parallel()) return v;
  const auto n = static_cast<std::size_t>(size_);
  int mine = to_int(v.size());
  std::vector<int> count(n), displ(n);
  check(MPI_Allgather(&mine, 1, MPI_INT, count.data(), 1, MPI_INT, MPI_COMM_WORLD),
        "MPI_Allgather");
  std::size_t tot = 0;
  for (std::size_t r = 0; r < n; ++r) {
    displ[r] = to_int(tot);
    tot += static_cast<std::size_t>(count[r]);
  }
  std::vector<double> out(tot);
  check(MPI_Allgatherv(v.data(), mine, MPI_DOUBLE, out.data(), count.data(), displ.data(),
                       MPI_DOUBLE, MPI_COMM_WORLD),
        "MPI_Allgatherv");
  return out;
}

void Communicator::shift(const std::vector<double>& to_left, const std::vector<double>& to_right,
                         std::vector<double>& from_left, std::vector<double>& from_right,
                         int last) const {
  if (!parallel() || rank_ > last) return;
  const int left = rank_ > 0 ? rank_ - 1 : MPI_PROC_NULL;
  const int right = rank_ < last ? rank_ + 1 : MPI_PROC_NULL;
  // Rightwards first (what goes right arrives from the left), then leftwards.
  check(MPI_Sendrecv(to_right.data(), right == MPI_PROC_NULL ? 0 : to_int(to_right.size()),
                     MPI_DOUBLE, right, 71, from_left.data(),
                     left == MPI_PROC_NULL ? 0 : to_int(from_left.size()), MPI_DOUBLE, left, 71,
                     MPI_COMM_WORLD, MPI_STATUS_IGNORE),
        "MPI_Sendrecv");
  check(MPI_Sendrecv(to_left.data(), left == MPI_PROC_NULL ? 0 : to_int(to_left.size()), MPI_DOUBLE,
                     left, 72, from_right.data(),
                     right == MPI_PROC_NULL ? 0 : to_int(from_right.size()), MPI_DOUBLE, right, 72,
                     MPI_COMM_WORLD, MPI_STATUS_IGNORE),
        "MPI_Sendrecv");
}

void Communicator::broadcast_bytes(std::vector<char>& v) const {
  std::uint64_t n = v.size();
  check(MPI_Bcast(&n, 1, MPI_UINT64_T, 0, MPI_COMM_WORLD), "MPI_Bcast");
  v.resize(n);
  check(MPI_Bcast(v.data(), to_int(v.size()), MPI_BYTE, 0, MPI_COMM_WORLD), "MPI_Bcast");
}

bool MpiSession::launched_by_mpi() {
  // mpirun (Open MPI), srun --mpi=pmix, and PMI-1/2 launchers set one of these.
  for (const char* v : {"OMPI_COMM_WORLD_SIZE", "PMIX_RANK", "PMI_RANK", "PMI_SIZE"})
    if (const char* s = std::getenv(v); s && *s) return true;
  return false;
}

MpiSession::MpiSession() {
  if (!launched_by_mpi()) return;
  int provided = 0;
  // Only the main thread calls MPI; OpenMP threads stay inside each rank's loops.
  check(MPI_Init_thread(nullptr, nullptr, MPI_THREAD_FUNNELED, &provided), "MPI_Init_thread");
  active_ = true;
}

MpiSession::~MpiSession() {
  if (active_) MPI_Finalize();
}

void MpiSession::abort(int code) const {
  if (active_ && Communicator::world().parallel()) MPI_Abort(MPI_COMM_WORLD, code);
}

}  // namespace gd::sim
