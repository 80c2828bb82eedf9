gd_add_test_suite(test_tracking
  exp_fit_test.cpp fragments_test.cpp geometry_test.cpp light_particles_test.cpp
  synthetic_tracking_test.cpp track_cli_test.cpp band_clip.cpp band_split_test.cpp
  split_classes_test.cpp)
target_link_libraries(test_tracking PRIVATE gd_tracking gd_samples)
add_dependencies(test_tracking track)
target_sources(test_tracking PRIVATE track_reader_test.cpp)
# The immobilized zone (docs/zone.md): library tests and the `zone` CLI.
target_sources(test_tracking PRIVATE immobilized_zone_test.cpp zone_case.cpp zone_cli_test.cpp
                                     zone_speed_map_test.cpp)
target_link_libraries(test_tracking PRIVATE gd_zone)
add_dependencies(test_tracking zone)
