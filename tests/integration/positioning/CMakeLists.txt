# ldst-positioning as a real process on loopback DDS against this test process.
include(${PROJECT_SOURCE_DIR}/tests/support/bus_test_env.cmake)
ldst_add_test(ldst_positioning_integration_tests LABEL integration TIMEOUT 60
  SOURCES positioning_test.cpp
  DEPS ldst_messages ldst_sim ldst_bus)
ldst_bus_test_env(ldst_positioning_integration_tests)
ldst_test_paths(ldst_positioning_integration_tests kPositioning "$<TARGET_FILE:ldst-positioning>")
add_dependencies(ldst_positioning_integration_tests ldst-positioning)
