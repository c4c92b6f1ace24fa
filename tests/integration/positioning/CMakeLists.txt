# ldst-positioning as a real process on loopback DDS against this test process.
include(${PROJECT_SOURCE_DIR}/tests/support/bus_test_env.cmake)
ldst_add_test(ldst_positioning_integration_tests LABEL integration TIMEOUT 60
  SOURCES positioning_test.cpp
  DEPS ldst_messages ldst_sim ldst_bus)
ldst_bus_test_env(ldst_positioning_integration_tests)
ldst_test_paths(ldst_positioning_integration_tests kPositioning "$<TARGET_FILE:ldst-positioning>")
add_dependencies(ldst_positioning_integration_tests ldst-positioning)

# A positioning restart (SIGKILL, 5 s down, same state_file): every observation positioned once.
ldst_add_test(positioning_restart_test LABEL integration TIMEOUT 90
  SOURCES positioning_restart_test.cpp
  DEPS ldst_messages ldst_sim ldst_bus)
ldst_bus_test_env(positioning_restart_test)
target_include_directories(positioning_restart_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
ldst_test_paths(positioning_restart_test kPositioning "$<TARGET_FILE:ldst-positioning>")
add_dependencies(positioning_restart_test ldst-positioning)
