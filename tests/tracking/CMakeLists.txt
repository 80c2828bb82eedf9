gd_add_test_suite(test_tracking
  exp_fit_test.cpp fragments_test.cpp geometry_test.cpp light_particles_test.cpp
  synthetic_tracking_test.cpp track_cli_test.cpp band_clip.cpp band_split_test.cpp)
target_link_libraries(test_tracking PRIVATE gd_tracking gd_samples)
add_dependencies(test_tracking track)
target_sources(test_tracking PRIVATE track_reader_test.cpp)
