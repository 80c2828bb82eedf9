# particle image velocimetry (MATPIV multipass)
add_library(gd_piv INTERFACE)
target_link_libraries(gd_piv INTERFACE gd_core)

add_executable(piv app/piv_main.cpp)
target_link_libraries(piv PRIVATE gd_piv)
