// A test program for `Decomposition.GasSolverIsBitIdenticalOnAnyRankCount`: the VANS solver of
// one grid with random rough coefficients, stepped over the ranks it was started on (the plain
// process is one rank), and its fields written by rank 0 as raw doubles, for the test to compare
// byte for byte between rank counts.
//   test_gas_mpi_worker NX NY NZ STEPS OUT
#include <chrono>
#include <cstdio>
#include <fstream>
#include <random>
#include <string>

#include "sim/gas/vans_solver.hpp"
#include "sim/parallel/communicator.hpp"

int main(int argc, char** argv) {
  using namespace gd::sim;
  if (argc != 6) {
    std::fprintf(stderr, "usage: test_gas_mpi_worker NX NY NZ STEPS OUT\n");
    return 2;
  }
  const MpiSession mpi;
  const Communicator comm = mpi.communicator();
  const GasGrid g({std::stoi(argv[1]), std::stoi(argv[2]), std::stoi(argv[3])}, 0.005);
  const int steps = std::stoi(argv[4]);
  FlowSettings fs;
  fs.inlet_velocity = 1.1;
  VansSolver v(g, fs);
  // The same draws on every rank (a fixed seed, consumed in the same order): a bed with a
  // moving, rough void fraction, exchange coefficient and particle velocity.
  std::mt19937_64 rng(20261221);
  std::uniform_real_distribution<double> u01(0, 1);
  const auto draw = [&] {
    for (std::size_t c = 0; c < g.cells(); ++c) {
      v.eps[c] = 0.4 + 0.6 * u01(rng);
      v.ksl[c] = 2e4 * u01(rng) * (1 - v.eps[c]);
      v.us[c] = {0.05 * (u01(rng) - 0.5), 0.05 * (u01(rng) - 0.5), 0.01 * (u01(rng) - 0.5)};
    }
  };
  draw();
  v.eps_old = v.eps;
  v.initialize_plug_flow();
  v.distribute(comm);
  std::vector<double> its;
  double seconds = 0;  // in step() (for bench/RESULTS.md: the CFD step alone over the ranks)
  for (int k = 0; k < steps; ++k) {
    v.eps_old = v.eps;
    draw();
    const auto t0 = std::chrono::steady_clock::now();
    const FlowStepInfo info = v.step(1e-4);
    seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    its.push_back(info.iterations);
    its.push_back(info.continuity);
  }
  if (comm.root()) {
    std::fprintf(stderr, "test_gas_mpi_worker: %d steps, %.4g s in step() on rank 0\n", steps,
                 seconds);
    std::ofstream out(argv[5], std::ios::binary);
    const auto put = [&](const std::vector<double>& a) {
      out.write(reinterpret_cast<const char*>(a.data()),
                static_cast<std::streamsize>(a.size() * sizeof(double)));
    };
    for (const auto& a : v.u) put(a);
    for (const auto& a : v.viscous_faces()) put(a);
    put(v.p);
    put(its);
    if (!out) return 1;
  }
  return 0;
}
