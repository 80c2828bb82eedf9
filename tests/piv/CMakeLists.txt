gd_add_test_suite(test_piv
  correlation_test.cpp filters_test.cpp granular_test.cpp piv_cli_test.cpp real_data_test.cpp
  synthetic_accuracy_test.cpp deformation_accuracy_test.cpp)
target_link_libraries(test_piv PRIVATE gd_piv gd_samples ${HDF5_CXX_LIBRARIES} ${HDF5_LIBRARIES})
add_dependencies(test_piv piv synthclip)
target_sources(test_piv PRIVATE field_reader_test.cpp derived_fields_test.cpp field_statistics_test.cpp
  preprocess_test.cpp field_files_test.cpp field_render_test.cpp)
# GCC 12's false -Wmaybe-uninitialized inside std::regex (a GCC 12 false positive), as for piv/field_xdmf.cpp.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  set_source_files_properties(field_files_test.cpp PROPERTIES COMPILE_OPTIONS
                              -Wno-maybe-uninitialized)
endif()
