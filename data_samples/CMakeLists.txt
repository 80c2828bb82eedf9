# `synthclip`: writes synthetic particle footage with a known displacement field (CI, demo, bench).
add_executable(synthclip synthclip_main.cpp displacement_fields.cpp)
target_link_libraries(synthclip PRIVATE gd_core)
