gd_add_test_suite(test_sim
  contact_law_test.cpp dynamics_test.cpp friction_test.cpp neighbor_test.cpp packing_test.cpp
  scenario_test.cpp sim_cli_test.cpp liggghts_fidelity_test.cpp contact_laws_test.cpp)
target_link_libraries(test_sim PRIVATE gd_sim)
add_dependencies(test_sim sim)
gd_add_test_suite(test_sim_gas gas_solver_test.cpp gas_particle_test.cpp gas_run_test.cpp
  multigrid_test.cpp)
add_dependencies(test_sim_gas sim)
target_link_libraries(test_sim_gas PRIVATE gd_sim)

# `mpirun -np N sim run` (sim/dem/decomposition.hpp): launches mpirun on the sim binary.
gd_add_test_suite(test_sim_mpi decomposition_test.cpp)
# GCC 12's false -Wmaybe-uninitialized inside std::regex under the sanitizer build, as for
# piv/field_xdmf.cpp.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  set_source_files_properties(decomposition_test.cpp PROPERTIES COMPILE_OPTIONS
                              -Wno-maybe-uninitialized)
endif()
# The gas solver alone over the ranks (Decomposition.GasSolverIsBitIdenticalOnAnyRankCount).
add_executable(test_gas_mpi_worker gas_mpi_worker.cpp)
target_link_libraries(test_gas_mpi_worker PRIVATE gd_sim)
add_dependencies(test_sim_mpi sim test_gas_mpi_worker)
target_link_libraries(test_sim_mpi PRIVATE gd_sim)

# The camera (sim/render/): geometry and determinism, and the analysis tools on rendered clips.
gd_add_test_suite(test_sim_render render_analysis_test.cpp render_camera_test.cpp
  render_presets_test.cpp droplet_components_test.cpp)
target_link_libraries(test_sim_render PRIVATE gd_sim_render gd_piv gd_tracking)
add_dependencies(test_sim_render sim frames)

# `sim sweep` (sim/sweep/): sweep files, local runs, a killed job, the Slurm array script.
gd_add_test_suite(test_sim_sweep sweep_test.cpp)
target_link_libraries(test_sim_sweep PRIVATE gd_sim_sweep)
add_dependencies(test_sim_sweep sim)

# gas.Umf = "measure" and its cache.
gd_add_test_suite(test_sim_check umf_cache_test.cpp)
target_link_libraries(test_sim_check PRIVATE gd_sim)
add_dependencies(test_sim_check sim)
# `sim check`'s run estimate against measured runs: timings, so alone (SERIAL).
gd_add_test_suite(test_sim_estimate SERIAL run_estimate_test.cpp)
target_link_libraries(test_sim_estimate PRIVATE gd_sim)
add_dependencies(test_sim_estimate sim)
