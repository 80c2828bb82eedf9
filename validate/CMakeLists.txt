# compare simulated and real footage, metric by metric
add_library(gd_validate INTERFACE)
target_link_libraries(gd_validate INTERFACE gd_core)

add_executable(validate app/validate_main.cpp)
target_link_libraries(validate PRIVATE gd_validate)
