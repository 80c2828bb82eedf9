gd_add_test_suite(test_e2e chain_test.cpp)
add_dependencies(test_e2e validate synthclip track piv)
# Tools on a full disk (tmpfs mounts: root only, skipped elsewhere).
gd_add_test_suite(test_full_disk full_disk_test.cpp)
add_dependencies(test_full_disk piv sim)
# PIV and track outputs bound to their footage: zone and validate refuse a foreign pairing.
gd_add_test_suite(test_footage_binding footage_binding_test.cpp)
target_link_libraries(test_footage_binding PRIVATE gd_core)
add_dependencies(test_footage_binding piv track zone validate synthclip)
