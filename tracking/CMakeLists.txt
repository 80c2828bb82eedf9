# Leading-edge tracker and splitting-angle fit (docs/architecture.md, Tracker).
add_library(gd_tracking
  components.cpp droplet_bodies.cpp edge_velocity.cpp exp_fit.cpp fragment_tracker.cpp
  light_particles.cpp overlay.cpp repetition_average.cpp segmentation.cpp settings.cpp
  splitting_angle.cpp track_job.cpp track_outputs.cpp track_reader.cpp track_report.cpp
  tracker.cpp)
target_link_libraries(gd_tracking PUBLIC gd_core)

add_executable(track app/track_main.cpp)
target_link_libraries(track PRIVATE gd_tracking)

# The immobilized zone under the droplet from PIV and the tracked edges (docs/zone.md); its own
# library because it reads piv's fields, which gd_tracking does not link.
add_library(gd_zone
  droplet_underside.cpp immobilized_zone.cpp zone_job.cpp zone_picture.cpp zone_speed_map.cpp
  zone_table.cpp)
target_link_libraries(gd_zone PUBLIC gd_tracking gd_piv)

add_executable(zone app/zone_main.cpp)
target_link_libraries(zone PRIVATE gd_zone)
