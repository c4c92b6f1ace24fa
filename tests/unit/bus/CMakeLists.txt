include(${PROJECT_SOURCE_DIR}/tests/support/bus_test_env.cmake)
ldst_add_test(ldst_bus_unit_tests LABEL unit TIMEOUT 60
  SOURCES bus_unit_test.cpp site_test.cpp topic_traits_test.cpp
    replay_window_test.cpp security_plugins_test.cpp tracker_partition_test.cpp
  DEPS ldst_bus ldst_messages ldst_service)
ldst_bus_test_env(ldst_bus_unit_tests)
