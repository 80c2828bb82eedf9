# leading-edge tracker and splitting-angle fit
add_library(gd_tracking INTERFACE)
target_link_libraries(gd_tracking INTERFACE gd_core)

add_executable(track app/track_main.cpp)
target_link_libraries(track PRIVATE gd_tracking)
