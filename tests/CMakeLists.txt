# Tests mirror the modules: tests/<module>/ holds that module's tests and its own CMakeLists.
add_library(gd_test_support STATIC support/test_support.cpp)
target_link_libraries(gd_test_support PUBLIC gd_core GTest::gtest opencv_imgcodecs)
target_compile_definitions(gd_test_support PUBLIC
  GD_SOURCE_DIR="${PROJECT_SOURCE_DIR}" GD_BIN_DIR="${CMAKE_RUNTIME_OUTPUT_DIRECTORY}")

# gd_add_test_suite(<name> [SERIAL] <sources>...): one executable per module, each test a CTest
# entry. SERIAL: its tests compare two timings taken minutes apart (a calibration against a
# run), so they run with no other test beside them; under `ctest -j2` a neighbour that loads
# the cores during one timing and not the other skews the ratio by 2x.
function(gd_add_test_suite name)
  cmake_parse_arguments(PARSE_ARGV 1 GD "SERIAL" "" "")
  add_executable(${name} ${GD_UNPARSED_ARGUMENTS})
  target_link_libraries(${name} PRIVATE gd_test_support GTest::gtest_main)
  set(serial FALSE)
  if(GD_SERIAL)
    set(serial TRUE)
  endif()
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 120 DISCOVERY_MODE PRE_TEST
                       PROPERTIES TIMEOUT 900 RUN_SERIAL ${serial})
endfunction()

# The include graph's shape (scripts/check-includes, docs/architecture.md): no loop between
# components or folders, no module including one above it; and the check itself catches each.
add_test(NAME Structure.IncludeGraphHasNoLoopAndNoArrowUp
         COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/scripts/check-includes ${PROJECT_SOURCE_DIR})
add_test(NAME Structure.IncludeCheckCatchesEachRule
         COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/scripts/check-includes --self-test)

foreach(module core sim piv tracking validate e2e)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/CMakeLists.txt)
    add_subdirectory(${module})
  endif()
endforeach()
