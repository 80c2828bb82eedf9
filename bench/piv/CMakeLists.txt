# PIV benchmarks: the correlation kernel (Google Benchmark) and, in ./run, whole-process timings
# of the `piv` CLI on the MATPIV Demo3 pair and on synthetic videos.
add_executable(piv_correlator_bench correlator_bench.cpp)
target_link_libraries(piv_correlator_bench PRIVATE gd_piv benchmark::benchmark)
