gd_add_test_suite(test_core
  atomic_path_test.cpp calibration_test.cpp cli_safety_test.cpp cli_test.cpp contact_sheet_test.cpp
  frame_source_test.cpp frame_source_errors_test.cpp gnuplot_test.cpp h5_file_test.cpp image_file_test.cpp
  output_safety_test.cpp photron_source_test.cpp progress_test.cpp real_frames_test.cpp synthclip_args_test.cpp
  synthetic_particles_test.cpp text_writers_test.cpp)
add_dependencies(test_core frames synthclip piv track sim validate)
