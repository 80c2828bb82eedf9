// Parallel HDF5 against gathered writes (issue 14): how a decomposed `sim run` should write one
// snapshot or checkpoint file of the paper's 470,000 particles. Built and run by
// bench/sim/h5_write_compare (it needs Debian's libhdf5-openmpi-dev, which the project's build
// does not use). Each rank holds the particles of an x-slab, whose ids are scattered over
// 0..N-1 as in a poured bed; the file holds them in id order, one row per particle:
//   gathered: MPI_Gatherv of (id, row) to rank 0, which orders them and writes the file alone
//             with the serial (sec2) driver — what `sim run` does;
//   parallel: MPI_Alltoallv of the rows to the rank owning their block of ids, then one
//             collective MPI-IO write of each rank's contiguous block.
// Prints the median wall time of each over the repetitions:
//   h5write ranks=<r> particles=<n> columns=<c> type=<float32|float64> gathered_s=<s>
//   parallel_s=<s> h5_write_compare N COLUMNS float32|float64 REPS DIR
#include <hdf5.h>
#include <mpi.h>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

namespace {

double value(long id, int col) {
  return 1e-3 * static_cast<double>(id % 1000003) + col;
}

// The rank whose slab holds particle `id`: positions scattered by the golden ratio, as a pour
// leaves ids with no relation to x.
int owner(long id, int ranks) {
  const double x = static_cast<double>(id) * 0.6180339887498949;
  return std::min(ranks - 1,
                  static_cast<int>((x - static_cast<double>(static_cast<long>(x))) * ranks));
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

template <class T>
hid_t h5type() {
  return sizeof(T) == 4 ? H5T_NATIVE_FLOAT : H5T_NATIVE_DOUBLE;
}

template <class T>
void run(long n, int cols, int reps, const std::string& dir, const char* tname) {
  int rank = 0, ranks = 1;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  MPI_Comm_size(MPI_COMM_WORLD, &ranks);
  // This rank's particles: ids and rows (the state a rank holds before a write).
  std::vector<long> ids;
  for (long id = 0; id < n; ++id)
    if (owner(id, ranks) == rank) ids.push_back(id);
  const auto c = static_cast<std::size_t>(cols);
  std::vector<T> rows(ids.size() * c);
  for (std::size_t k = 0; k < ids.size(); ++k)
    for (int j = 0; j < cols; ++j)
      rows[k * c + static_cast<std::size_t>(j)] = static_cast<T>(value(ids[k], j));
  const hsize_t dims[2] = {static_cast<hsize_t>(n), static_cast<hsize_t>(cols)};
  std::vector<double> tg, tp;
  for (int rep = 0; rep < reps; ++rep) {
    // Gathered: everything to rank 0, which writes alone.
    MPI_Barrier(MPI_COMM_WORLD);
    double t0 = MPI_Wtime();
    {
      const int mine = static_cast<int>(ids.size());
      std::vector<int> count(static_cast<std::size_t>(ranks)),
          displ(static_cast<std::size_t>(ranks));
      MPI_Gather(&mine, 1, MPI_INT, count.data(), 1, MPI_INT, 0, MPI_COMM_WORLD);
      std::vector<int> rcount(count.size()), rdispl(count.size());
      long total = 0;
      for (std::size_t r = 0; r < count.size(); ++r) {
        displ[r] = static_cast<int>(total);
        total += count[r];
      }
      std::vector<long> all_ids(rank == 0 ? static_cast<std::size_t>(total) : 0);
      MPI_Gatherv(ids.data(), mine, MPI_LONG, all_ids.data(), count.data(), displ.data(), MPI_LONG,
                  0, MPI_COMM_WORLD);
      for (std::size_t r = 0; r < count.size(); ++r) {
        rcount[r] = count[r] * cols * static_cast<int>(sizeof(T));
        rdispl[r] = displ[r] * cols * static_cast<int>(sizeof(T));
      }
      std::vector<T> all(rank == 0 ? static_cast<std::size_t>(total) * c : 0);
      MPI_Gatherv(rows.data(), mine * cols * static_cast<int>(sizeof(T)), MPI_BYTE, all.data(),
                  rcount.data(), rdispl.data(), MPI_BYTE, 0, MPI_COMM_WORLD);
      if (rank == 0) {
        std::vector<T> ordered(static_cast<std::size_t>(n) * c);
        for (std::size_t k = 0; k < all_ids.size(); ++k)
          std::memcpy(&ordered[static_cast<std::size_t>(all_ids[k]) * c], &all[k * c],
                      c * sizeof(T));
        const std::string path = dir + "/gathered.h5";
        const hid_t f = H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
        const hid_t sp = H5Screate_simple(2, dims, nullptr);
        const hid_t d = H5Dcreate2(f, "x", h5type<T>(), sp, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
        if (H5Dwrite(d, h5type<T>(), H5S_ALL, H5S_ALL, H5P_DEFAULT, ordered.data()) < 0)
          MPI_Abort(MPI_COMM_WORLD, 1);
        H5Dclose(d);
        H5Sclose(sp);
        H5Fclose(f);
      }
    }
    MPI_Barrier(MPI_COMM_WORLD);
    tg.push_back(MPI_Wtime() - t0);

    // Parallel: rows to the owners of their id blocks, then one collective write.
    MPI_Barrier(MPI_COMM_WORLD);
    t0 = MPI_Wtime();
    {
      const auto block_lo = [&](int r) { return n * r / ranks; };
      std::vector<std::vector<char>> out(static_cast<std::size_t>(ranks));
      const std::size_t item = sizeof(long) + c * sizeof(T);
      for (std::size_t k = 0; k < ids.size(); ++k) {
        int r = static_cast<int>(ids[k] * ranks / n);
        while (r + 1 < ranks && ids[k] >= block_lo(r + 1)) ++r;
        while (ids[k] < block_lo(r)) --r;
        auto& o = out[static_cast<std::size_t>(r)];
        const std::size_t at = o.size();
        o.resize(at + item);
        std::memcpy(&o[at], &ids[k], sizeof(long));
        std::memcpy(&o[at + sizeof(long)], &rows[k * c], c * sizeof(T));
      }
      std::vector<int> sc(static_cast<std::size_t>(ranks)), sd(sc.size()), rc(sc.size()),
          rd(sc.size());
      std::vector<char> sbuf;
      for (std::size_t r = 0; r < sc.size(); ++r) {
        sd[r] = static_cast<int>(sbuf.size());
        sc[r] = static_cast<int>(out[r].size());
        sbuf.insert(sbuf.end(), out[r].begin(), out[r].end());
      }
      MPI_Alltoall(sc.data(), 1, MPI_INT, rc.data(), 1, MPI_INT, MPI_COMM_WORLD);
      std::size_t rtot = 0;
      for (std::size_t r = 0; r < rc.size(); ++r) {
        rd[r] = static_cast<int>(rtot);
        rtot += static_cast<std::size_t>(rc[r]);
      }
      std::vector<char> rbuf(rtot);
      MPI_Alltoallv(sbuf.data(), sc.data(), sd.data(), MPI_BYTE, rbuf.data(), rc.data(), rd.data(),
                    MPI_BYTE, MPI_COMM_WORLD);
      const long lo = block_lo(rank), hi = block_lo(rank + 1);
      std::vector<T> block(static_cast<std::size_t>(hi - lo) * c);
      for (std::size_t at = 0; at < rtot; at += item) {
        long id = 0;
        std::memcpy(&id, &rbuf[at], sizeof(long));
        std::memcpy(&block[static_cast<std::size_t>(id - lo) * c], &rbuf[at + sizeof(long)],
                    c * sizeof(T));
      }
      const hid_t fapl = H5Pcreate(H5P_FILE_ACCESS);
      H5Pset_fapl_mpio(fapl, MPI_COMM_WORLD, MPI_INFO_NULL);
      const std::string path = dir + "/parallel.h5";
      const hid_t f = H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, fapl);
      const hid_t sp = H5Screate_simple(2, dims, nullptr);
      const hid_t d = H5Dcreate2(f, "x", h5type<T>(), sp, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
      const hsize_t start[2] = {static_cast<hsize_t>(lo), 0};
      const hsize_t cnt[2] = {static_cast<hsize_t>(hi - lo), static_cast<hsize_t>(cols)};
      H5Sselect_hyperslab(sp, H5S_SELECT_SET, start, nullptr, cnt, nullptr);
      const hid_t mem = H5Screate_simple(2, cnt, nullptr);
      const hid_t dx = H5Pcreate(H5P_DATASET_XFER);
      H5Pset_dxpl_mpio(dx, H5FD_MPIO_COLLECTIVE);
      if (H5Dwrite(d, h5type<T>(), mem, sp, dx, block.data()) < 0) MPI_Abort(MPI_COMM_WORLD, 1);
      H5Pclose(dx);
      H5Sclose(mem);
      H5Dclose(d);
      H5Sclose(sp);
      H5Fclose(f);
      H5Pclose(fapl);
    }
    MPI_Barrier(MPI_COMM_WORLD);
    tp.push_back(MPI_Wtime() - t0);
  }
  if (rank == 0)
    std::printf(
        "h5write ranks=%d particles=%ld columns=%d type=%s gathered_s=%.4g parallel_s=%.4g\n",
        ranks, n, cols, tname, median(tg), median(tp));
}

}  // namespace

int main(int argc, char** argv) {
  MPI_Init(&argc, &argv);
  if (argc != 6) {
    std::fprintf(stderr, "usage: h5_write_compare N COLUMNS float32|float64 REPS DIR\n");
    MPI_Abort(MPI_COMM_WORLD, 2);
  }
  const long n = std::stol(argv[1]);
  const int cols = std::stoi(argv[2]), reps = std::stoi(argv[4]);
  if (std::string(argv[3]) == "float32")
    run<float>(n, cols, reps, argv[5], "float32");
  else
    run<double>(n, cols, reps, argv[5], "float64");
  MPI_Finalize();
  return 0;
}
