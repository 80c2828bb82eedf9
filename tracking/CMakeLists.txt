# Leading-edge tracker and splitting-angle fit (docs/architecture.md, Tracker).
add_library(gd_tracking
  components.cpp droplet_bodies.cpp edge_velocity.cpp exp_fit.cpp fragment_tracker.cpp leading_edges.cpp
  light_particles.cpp overlay.cpp repetition_average.cpp segmentation.cpp settings.cpp
  splitting_angle.cpp track_job.cpp track_outputs.cpp track_reader.cpp track_report.cpp
  tracker.cpp)
target_link_libraries(gd_tracking PUBLIC gd_core)

add_executable(track app/track_main.cpp)
target_link_libraries(track PRIVATE gd_tracking)
