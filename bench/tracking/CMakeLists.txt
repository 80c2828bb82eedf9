# Tracker throughput: per-stage and whole-pipeline timings on synthetic and real frames.
add_executable(bench_tracking bench_tracking.cpp)
target_link_libraries(bench_tracking PRIVATE gd_tracking gd_samples benchmark::benchmark opencv_imgcodecs)
target_compile_definitions(bench_tracking PRIVATE GD_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
