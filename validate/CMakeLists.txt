# Simulation against experiment, metric by metric, and against the paper's facts
# (docs/validate.md).
add_library(gd_validate
  alignment.cpp comparison.cpp mask_compare.cpp metric.cpp paper_facts.cpp piv_compare.cpp
  piv_snapshot.cpp report.cpp side.cpp tolerances.cpp validate_job.cpp)
target_link_libraries(gd_validate PUBLIC gd_core gd_piv gd_tracking)

add_executable(validate app/validate_main.cpp)
target_link_libraries(validate PRIVATE gd_validate)
