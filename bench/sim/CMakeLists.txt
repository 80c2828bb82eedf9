add_executable(bench_sim_dem dem_bench.cpp)
target_link_libraries(bench_sim_dem PRIVATE gd_sim)
add_executable(bench_sim_gas gas_bench.cpp)
target_link_libraries(bench_sim_gas PRIVATE gd_sim)

add_executable(bench_sim_render render_bench.cpp)
target_link_libraries(bench_sim_render PRIVATE gd_sim_render)

# The split search (bench/sim/split_search): a run's droplet measured from its particles.
add_executable(bench_droplet_metrics split_search/droplet_metrics.cpp)
target_link_libraries(bench_droplet_metrics PRIVATE gd_sim_render)
