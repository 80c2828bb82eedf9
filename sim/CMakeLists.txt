# CFD-DEM simulator of the vibro-fluidized bed: the DEM core (dem/), the gas coupling
# interface (gas/), scenarios and packings (scene/), snapshots and checkpoints (io/).
add_library(gd_sim
  dem/cell_verlet_search.cpp dem/dem_factory.cpp dem/contact_history.cpp dem/energy.cpp dem/contact_traversal.cpp
  dem/integrator.cpp dem/materials.cpp dem/neighbor_list.cpp coupled/simulation.cpp dem/system.cpp
  dem/decomposition.cpp dem/vibration.cpp dem/walls.cpp
  gas/drag_factory.cpp gas/gas_factory.cpp gas/koch_hill_drag.cpp gas/schiller_naumann_drag.cpp
  gas/gas_columns.cpp gas/multigrid_preconditioner.cpp gas/vans_gas.cpp gas/vans_solver.cpp gas/void_fraction.cpp
  scene/lattice.cpp scene/packing.cpp scene/scenario.cpp scene/simulation_builder.cpp scene/toml_reader.cpp
  io/run_lock.cpp io/run_store.cpp io/runner.cpp io/snapshot.cpp dem/state_io.cpp
  io/umf_sweep.cpp io/xdmf.cpp
  parallel/communicator.cpp)
# gas.Umf = "measure" and its cache (docs/umf-cache.md); `sim check`'s run estimate.
target_sources(gd_sim PRIVATE io/umf_cache.cpp io/run_estimate.cpp)
target_link_libraries(gd_sim PUBLIC gd_core PRIVATE MPI::MPI_CXX)

# `sim sweep` (docs/sweep.md): sweep files, the sweep folder, local and Slurm execution. Jobs run
# as `sim run` subprocesses, so this library needs only the scenario and packing code.
add_library(gd_sim_sweep sweep/sweep_spec.cpp sweep/sweep_runner.cpp sweep/slurm_script.cpp)
target_link_libraries(gd_sim_sweep PUBLIC gd_sim)
# No FMA contraction: the serial and threaded force loops must round identically so results do
# not depend on the thread count (sim/dem/contact_traversal.hpp).
target_compile_options(gd_sim PRIVATE -ffp-contract=off -fno-math-errno)

# The camera (render/): synthetic footage of a run and its ground truth (docs/rendering.md). A
# library of its own (OpenCV's imaging); the ground truth applies the leading-edge rule the
# tracker applies, from core (core/leading_edges.hpp), so sim does not depend on tracking.
add_library(gd_sim_render
  render/camera.cpp render/camera_options.cpp render/clip_recorder.cpp render/droplet_components.cpp render/frame_renderer.cpp render/ground_truth.cpp
  render/live_render.cpp render/run_timeline.cpp)
target_link_libraries(gd_sim_render PUBLIC gd_sim)

add_executable(sim app/sim_main.cpp)
# GCC 12 reports a false maybe-uninitialized inside Eigen's ConjugateGradient when it inlines the
# AVX-512 packet code; the warning is in Eigen, not in the solver.
set_source_files_properties(gas/vans_solver.cpp PROPERTIES COMPILE_OPTIONS -Wno-maybe-uninitialized)
target_link_libraries(sim PRIVATE gd_sim gd_sim_render gd_sim_sweep)
target_compile_definitions(sim PRIVATE GD_PRESETS_DIR="${PROJECT_SOURCE_DIR}/sim/scene/presets")
