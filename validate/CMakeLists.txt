# Simulation against experiment, metric by metric, and against the paper's facts
# (docs/validate.md).
add_library(gd_validate
  alignment.cpp comparison.cpp mask_compare.cpp metric.cpp paper_facts.cpp piv_compare.cpp
  piv_snapshot.cpp report.cpp side.cpp tolerances.cpp validate_job.cpp)
target_link_libraries(gd_validate PUBLIC gd_core gd_piv gd_tracking)

add_executable(validate app/validate_main.cpp)
target_link_libraries(validate PRIVATE gd_validate)
# GCC 12 reports a false -Wrestrict inside std::string's assign when it inlines compare_masks
# (a known GCC 12 false positive, PR 105329); the code is a plain assignment of a literal.
set_source_files_properties(mask_compare.cpp PROPERTIES COMPILE_OPTIONS -Wno-restrict)
