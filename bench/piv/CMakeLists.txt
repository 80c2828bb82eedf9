# PIV benchmarks: the correlation kernel (Google Benchmark) and, in ./run, whole-process timings
# of the `piv` CLI on the MATPIV Demo3 pair and on synthetic videos.
add_executable(piv_correlator_bench correlator_bench.cpp)
target_link_libraries(piv_correlator_bench PRIVATE gd_piv benchmark::benchmark)

# One synthetic pair with its exact per-pixel displacement, for the side-by-side accuracy
# benchmark ./accuracy (ours against OpenPIV-python, same images, same scoring).
add_executable(piv_accuracy_case accuracy_case.cpp)
target_link_libraries(piv_accuracy_case PRIVATE gd_samples opencv_imgcodecs)
