# Particle image velocimetry: MATPIV 1.6.1 'multin' multipass on FFTW3, with window
# deformation, filters, masks, sequences and their outputs (docs/architecture.md, PIV).
pkg_check_modules(FFTW3F REQUIRED IMPORTED_TARGET fftw3f)

add_library(gd_piv
  correlation_peak.cpp correlation_uncertainty.cpp derived_fields.cpp fft_correlator.cpp
  field_average.cpp field_statistics.cpp field_xdmf.cpp
  field_output.cpp field_reader.cpp field_render.cpp field_resample.cpp image_deform.cpp
  mat_output.cpp multipass.cpp nan_fill.cpp pair_stream.cpp particle_image_stats.cpp piv_job.cpp piv_mask.cpp
  preprocess.cpp
  vector_field.cpp vector_filters.cpp)
# HDF5 directly for the XDMF and field outputs.
target_link_libraries(gd_piv PUBLIC gd_core PRIVATE PkgConfig::FFTW3F ${HDF5_CXX_LIBRARIES}
  ${HDF5_LIBRARIES})

add_executable(piv app/piv_main.cpp)
target_link_libraries(piv PRIVATE gd_piv)
# GCC 12 warns -Wmaybe-uninitialized inside libstdc++'s std::regex (std::function in its NFA state)
# at -O2 with the sanitizers: a false positive of GCC 12 in the library, not in our code.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  set_source_files_properties(field_xdmf.cpp PROPERTIES COMPILE_OPTIONS -Wno-maybe-uninitialized)
endif()
