# Named displacement fields and a synthetic granular droplet (used by synthclip, the PIV and
# tracker tests and benchmarks), and
# `synthclip`, which writes synthetic particle footage with a known field (CI, demo, bench).
add_library(gd_samples displacement_fields.cpp synthetic_droplet.cpp)
target_link_libraries(gd_samples PUBLIC gd_core)

add_executable(synthclip synthclip_main.cpp)
target_link_libraries(synthclip PRIVATE gd_samples)
