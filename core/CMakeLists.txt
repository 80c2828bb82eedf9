add_library(gd_core
  atomic_path.cpp calibration.cpp cli.cpp csv_writer.cpp error.cpp frame_sink.cpp
  frame_source.cpp gnuplot.cpp h5_file.cpp image_list_source.cpp json_writer.cpp progress.cpp
  provenance.cpp synthetic_particles.cpp tiff_stack_source.cpp video_source.cpp
  ${GD_VERSION_CPP})
add_dependencies(gd_core gd_version_gen)
target_include_directories(gd_core PUBLIC ${PROJECT_SOURCE_DIR} ${HDF5_INCLUDE_DIRS})
target_compile_definitions(gd_core PUBLIC ${HDF5_DEFINITIONS})
target_link_libraries(gd_core
  PUBLIC gd_warnings ${OpenCV_LIBS} Eigen3::Eigen CLI11::CLI11 nlohmann_json::nlohmann_json
         PkgConfig::TOMLPP OpenMP::OpenMP_CXX
  PRIVATE ${HDF5_LIBRARIES} ${HDF5_CXX_LIBRARIES} PkgConfig::TIFF)

add_executable(frames app/frames_main.cpp)
target_link_libraries(frames PRIVATE gd_core)
