gd_add_test_suite(test_e2e chain_test.cpp)
add_dependencies(test_e2e validate synthclip track piv)
# Tools on a full disk (tmpfs mounts: root only, skipped elsewhere).
gd_add_test_suite(test_full_disk full_disk_test.cpp)
add_dependencies(test_full_disk piv sim)
