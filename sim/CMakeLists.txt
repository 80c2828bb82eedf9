# CFD-DEM simulator of the vibro-fluidized bed: the DEM core (dem/), the gas coupling
# interface (gas/), scenarios and packings (scene/), snapshots and checkpoints (io/).
add_library(gd_sim
  dem/cell_verlet_search.cpp dem/contact_history.cpp dem/energy.cpp dem/hertz_mindlin.cpp
  dem/integrator.cpp dem/materials.cpp dem/neighbor_list.cpp dem/simulation.cpp dem/system.cpp
  dem/vibration.cpp dem/walls.cpp
  scene/lattice.cpp scene/packing.cpp scene/scenario.cpp scene/toml_reader.cpp
  io/run_lock.cpp io/run_store.cpp io/runner.cpp io/snapshot.cpp io/state_io.cpp io/stop_signal.cpp io/xdmf.cpp)
target_link_libraries(gd_sim PUBLIC gd_core)
# No FMA contraction: the serial and threaded force loops must round identically so results do
# not depend on the thread count (sim/dem/hertz_mindlin.hpp).
target_compile_options(gd_sim PRIVATE -ffp-contract=off -fno-math-errno)

add_executable(sim app/sim_main.cpp)
target_link_libraries(sim PRIVATE gd_sim)
