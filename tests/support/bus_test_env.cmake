# Shared by every suite that runs DDS (include it, then ldst_bus_test_env(<target>)): the
# loopback-only Cyclone configuration every bus test runs with. deploy/cyclonedds/loopback.xml when present, else the bus's own
# tests/integration/bus/loopback.xml.
if(EXISTS ${PROJECT_SOURCE_DIR}/deploy/cyclonedds/loopback.xml)
  set(LDST_BUS_LOOPBACK_XML ${PROJECT_SOURCE_DIR}/deploy/cyclonedds/loopback.xml)
else()
  set(LDST_BUS_LOOPBACK_XML ${PROJECT_SOURCE_DIR}/tests/integration/bus/loopback.xml)
endif()

# ldst_bus_test_env(<gtest target>): gives the test the URI (test_paths::kBusLoopbackUri) (it setenv()s it before
# creating any participant) and sets CYCLONEDDS_URI in the ctest environment of every test
# gtest_discover_tests found in it (an include file run after the discovered-tests file, which
# defines <target>_TESTS).
function(ldst_bus_test_env target)
  ldst_test_paths(${target} kBusLoopbackUri "file://${LDST_BUS_LOOPBACK_XML}")
  target_include_directories(${target} PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
  set(env_file ${CMAKE_CURRENT_BINARY_DIR}/${target}_env.cmake)
  file(WRITE ${env_file}
    "if(${target}_TESTS)\n"
    "  set_tests_properties(\${${target}_TESTS} PROPERTIES ENVIRONMENT_MODIFICATION\n"
    "    \"CYCLONEDDS_URI=set:file://${LDST_BUS_LOOPBACK_XML}\")\n"
    "endif()\n")
  set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES ${env_file})
endfunction()
