gd_add_test_suite(test_sim
  contact_law_test.cpp dynamics_test.cpp friction_test.cpp neighbor_test.cpp packing_test.cpp
  scenario_test.cpp sim_cli_test.cpp liggghts_fidelity_test.cpp)
target_link_libraries(test_sim PRIVATE gd_sim)
add_dependencies(test_sim sim)
