include(${PROJECT_SOURCE_DIR}/tests/support/bus_test_env.cmake)

# The publisher the integration tests start as a separate process.
add_executable(ldst_bus_probe bus_probe.cpp)
target_link_libraries(ldst_bus_probe PRIVATE ldst_bus)
ldst_target_warnings(ldst_bus_probe)
ldst_test_paths(ldst_bus_probe kBusLoopbackUri "file://${LDST_BUS_LOOPBACK_XML}")

ldst_add_test(ldst_bus_integration_tests LABEL integration TIMEOUT 90
  SOURCES bus_integration_test.cpp
  DEPS ldst_bus)
ldst_bus_test_env(ldst_bus_integration_tests)
add_dependencies(ldst_bus_integration_tests ldst_bus_probe)
ldst_test_paths(ldst_bus_integration_tests kBusProbe "$<TARGET_FILE:ldst_bus_probe>")
