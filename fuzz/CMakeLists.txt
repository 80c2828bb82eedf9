# libFuzzer targets, one per parser (issue 9): scenario TOML, --config TOML, calibration TOML,
# and the PNG, TIFF, BMP and AVI frame readers. Configured only with -DGD_FUZZ=ON and clang;
# `make fuzz` builds them with AddressSanitizer and runs each for FUZZ_SECONDS on its seed
# corpus (fuzz/corpus/<target>/).
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "GD_FUZZ needs clang (libFuzzer): configure with -DCMAKE_CXX_COMPILER=clang++")
endif()

add_custom_target(gd_fuzz)
function(gd_fuzz_target name source)
  add_executable(${name} ${source} ${ARGN})
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_libraries(${name} PRIVATE gd_core)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer,address)
  add_dependencies(gd_fuzz ${name})
endfunction()

# The scenario reader and what it calls, without the rest of the simulator.
gd_fuzz_target(fuzz_scenario fuzz_scenario.cpp
  ${PROJECT_SOURCE_DIR}/sim/scene/scenario.cpp ${PROJECT_SOURCE_DIR}/sim/scene/toml_reader.cpp
  ${PROJECT_SOURCE_DIR}/sim/dem/materials.cpp ${PROJECT_SOURCE_DIR}/sim/dem/walls.cpp
  ${PROJECT_SOURCE_DIR}/sim/dem/vibration.cpp)
gd_fuzz_target(fuzz_calibration fuzz_calibration.cpp)
gd_fuzz_target(fuzz_cli_config fuzz_cli_config.cpp)
foreach(fmt png tif bmp avi)
  gd_fuzz_target(fuzz_frames_${fmt} fuzz_frames.cpp)
  target_compile_definitions(fuzz_frames_${fmt} PRIVATE GD_FUZZ_EXTENSION=".${fmt}")
endforeach()
