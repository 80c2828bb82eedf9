# CFD-DEM simulator of the vibro-fluidized bed
add_library(gd_sim INTERFACE)
target_link_libraries(gd_sim INTERFACE gd_core)

add_executable(sim app/sim_main.cpp)
target_link_libraries(sim PRIVATE gd_sim)
