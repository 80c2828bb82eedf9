#pragma once
// No gas: F_fp = 0. The DEM-only simulator (vibrated bed without fluidization).
#include "sim/gas/gas_coupling.hpp"

namespace gd::sim {

class NoGas : public GasCoupling {
 public:
  std::string name() const override { return "none"; }
  int interval() const override { return 1; }
  void couple(System&, const CouplingContext&) override {}
};

}  // namespace gd::sim
