cmake_minimum_required(VERSION 3.25)
project(granudrop VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

option(GD_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(GD_NATIVE "Optimise for the build machine (-march=native)" ON)
option(GD_BUILD_TESTS "Build the test suite" ON)
option(GD_BUILD_BENCH "Build benchmark programs under bench/" ON)
option(GD_FUZZ "Build the libFuzzer targets under fuzz/ (clang; `make fuzz`)" OFF)

set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs videoio)
# Only core/video (the codec plugin) links videoio and imgcodecs; the tools link opencv_core and
# _imgproc only (core/image_file.hpp says why). Tests and benchmarks may use imgcodecs directly.
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(HDF5 REQUIRED COMPONENTS C CXX)
find_package(OpenMP REQUIRED COMPONENTS CXX)
# Open MPI (Debian's openmpi-bin, libopenmpi-dev): only the simulator links it (sim/parallel).
find_package(MPI REQUIRED COMPONENTS CXX)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(FFTW3 REQUIRED IMPORTED_TARGET fftw3)
pkg_check_modules(TOMLPP REQUIRED IMPORTED_TARGET tomlplusplus)
pkg_check_modules(TIFF REQUIRED IMPORTED_TARGET libtiff-4)
pkg_check_modules(STB REQUIRED IMPORTED_TARGET stb)
pkg_check_modules(MATIO REQUIRED IMPORTED_TARGET matio)  # MAT-files (core/mat_file.hpp)
find_package(PNG REQUIRED)  # PNG frames through libpng directly (core/image_file.hpp)

add_library(gd_warnings INTERFACE)
target_compile_options(gd_warnings INTERFACE -Wall -Wextra -Wpedantic)
if(GD_NATIVE AND NOT GD_SANITIZE)
  target_compile_options(gd_warnings INTERFACE -march=native)
endif()
if(GD_SANITIZE)
  target_compile_options(gd_warnings INTERFACE -fsanitize=address,undefined -fno-omit-frame-pointer
                                               -fno-sanitize-recover=undefined)
  target_link_options(gd_warnings INTERFACE -fsanitize=address,undefined)
endif()

# Version string from git, refreshed at every build.
set(GD_VERSION_CPP ${CMAKE_BINARY_DIR}/generated/version.cpp)
add_custom_target(gd_version_gen
  COMMAND ${CMAKE_COMMAND} -DSRC=${CMAKE_SOURCE_DIR} -DOUT=${GD_VERSION_CPP}
          -DBASE_VERSION=${PROJECT_VERSION} -P ${CMAKE_SOURCE_DIR}/cmake/version.cmake
  BYPRODUCTS ${GD_VERSION_CPP}
  COMMENT "granudrop version from git")

# One library per module, each with a thin CLI in its app/ folder.
add_subdirectory(core)
add_subdirectory(sim)
add_subdirectory(piv)
add_subdirectory(tracking)
add_subdirectory(validate)
add_subdirectory(data_samples)

if(GD_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
  add_subdirectory(tests)
endif()
if(GD_BUILD_BENCH AND NOT GD_SANITIZE)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()
if(GD_FUZZ)
  add_subdirectory(fuzz)
endif()
