#pragma once
// The XDMF sidecar of a run file (run.xdmf next to run.h5): a temporal collection of point
// clouds, one per snapshot, with velocity, angular velocity, radius, type, coordination and
// normal force as point attributes, so ParaView (Xdmf3 reader) opens the snapshots directly;
// glyph by `radius` to see spheres. With a gas grid, a second temporal collection "gas" holds
// the cells (3DCoRectMesh) with ε, p and the superficial velocity as cell attributes, so
// particles and gas show together.
#include <filesystem>
#include <vector>

#include "sim/gas/gas_grid.hpp"

namespace gd {
class OutputSet;
}

namespace gd::sim {

struct XdmfSnapshot {
  long index = 0;
  double time = 0;
};

// `h5_name`: the run file as the sidecar refers to it (relative, same folder).
void write_xdmf(const std::filesystem::path& path, const std::string& h5_name,
                std::size_t particles, const std::vector<XdmfSnapshot>& snapshots,
                bool double_precision, const GasGrid* gas = nullptr, OutputSet* outputs = nullptr);

}  // namespace gd::sim
