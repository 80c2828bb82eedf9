# Benchmark programs and peer comparisons, one folder per module (not part of `make test`).
foreach(module core sim piv tracking validate)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/CMakeLists.txt)
    add_subdirectory(${module})
  endif()
endforeach()
