# The frame base classes, shared by gd_core and the video plugin (each holds its own copy;
# the plugin is loaded RTLD_LOCAL).
add_library(gd_frames_base STATIC atomic_path.cpp checked_file.cpp error.cpp frame_source_base.cpp
  io_error.cpp output_commit.cpp output_lock.cpp output_manifest.cpp output_set.cpp)
set_target_properties(gd_frames_base PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_include_directories(gd_frames_base PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(gd_frames_base PUBLIC gd_warnings opencv_core opencv_imgproc)

# Video I/O as a plugin loaded on first use: OpenCV's videoio drags in FFmpeg and ~100 more
# libraries whose loading would otherwise slow every process start (core/video_plugin_api.hpp).
add_library(gd_video MODULE video/image_codecs.cpp video/video_plugin.cpp video/video_sink.cpp
  video/video_source.cpp)
set_target_properties(gd_video PROPERTIES PREFIX "" LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib
                                          CXX_VISIBILITY_PRESET hidden)
target_link_libraries(gd_video PRIVATE gd_frames_base opencv_videoio opencv_imgcodecs)
add_library(gd_video_runtime INTERFACE)
add_dependencies(gd_video_runtime gd_video)

add_library(gd_core
  batch_outputs.cpp bead_drawing.cpp calibration.cpp calibration_options.cpp cli.cpp contact_sheet.cpp csv_reader.cpp csv_writer.cpp frame_sink_factory.cpp leading_edges.cpp mat_file.cpp number_text.cpp
  footage_fingerprint.cpp frame_source.cpp gnuplot.cpp h5_file.cpp image_file.cpp image_integrity.cpp image_list_source.cpp interrupt.cpp json_writer.cpp
  photron_header.cpp photron_source.cpp piv_grid.cpp png_codec.cpp progress.cpp provenance.cpp suggest.cpp synthetic_particles.cpp
  tiff_file.cpp tiff_stack_source.cpp video_backend.cpp ${GD_VERSION_CPP})
add_dependencies(gd_core gd_version_gen)
target_include_directories(gd_core PUBLIC ${PROJECT_SOURCE_DIR} ${HDF5_INCLUDE_DIRS})
target_compile_definitions(gd_core PUBLIC ${HDF5_DEFINITIONS}
  PRIVATE GD_VIDEO_PLUGIN_BUILD_PATH="${CMAKE_BINARY_DIR}/lib/gd_video.so")
target_link_libraries(gd_core
  PUBLIC gd_frames_base gd_warnings opencv_core opencv_imgproc Eigen3::Eigen
         CLI11::CLI11 nlohmann_json::nlohmann_json PkgConfig::TOMLPP OpenMP::OpenMP_CXX
         gd_video_runtime ${CMAKE_DL_LIBS}
  PRIVATE ${HDF5_LIBRARIES} ${HDF5_CXX_LIBRARIES} PkgConfig::TIFF PNG::PNG PkgConfig::STB
          PkgConfig::MATIO)

add_executable(frames app/frames_main.cpp)
target_link_libraries(frames PRIVATE gd_core)
