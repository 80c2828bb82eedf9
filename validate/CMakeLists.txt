# Simulation against experiment, metric by metric, and against the paper's facts
# (docs/validate.md).
# The shipped tolerances file, compiled in as text (Tolerances::shipped_null reads its [null]).
file(READ ${CMAKE_CURRENT_SOURCE_DIR}/default_tolerances.toml GD_SHIPPED_TOLERANCES)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS default_tolerances.toml)
configure_file(shipped_tolerances.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/shipped_tolerances.cpp @ONLY)
add_library(gd_validate
  alignment.cpp comparison.cpp mask_compare.cpp metric.cpp null_spread.cpp paper_facts.cpp
  piv_compare.cpp piv_snapshot.cpp report.cpp side.cpp student_t.cpp tolerances.cpp validate_job.cpp
  ${CMAKE_CURRENT_BINARY_DIR}/shipped_tolerances.cpp)
target_link_libraries(gd_validate PUBLIC gd_core gd_piv gd_tracking)

add_executable(validate app/validate_main.cpp)
target_link_libraries(validate PRIVATE gd_validate)
# GCC 12 reports a false -Wrestrict inside std::string's assign when it inlines compare_masks
# (a known GCC 12 false positive, PR 105329); the code is a plain assignment of a literal.
set_source_files_properties(mask_compare.cpp PROPERTIES COMPILE_OPTIONS -Wno-restrict)
