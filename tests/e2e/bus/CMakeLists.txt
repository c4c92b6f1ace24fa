# The bus end to end: the real ldst-ingest, ldst-positioning and ldst-calibration processes on
# loopback DDS, driven and checked by the test (LABEL e2e).
if(NOT TARGET ldst-ingest OR NOT TARGET ldst-positioning OR NOT TARGET ldst-calibration)
  message(STATUS "tests/e2e/bus: ldst-ingest, ldst-positioning or ldst-calibration missing; not built")
  return()
endif()
include(${PROJECT_SOURCE_DIR}/tests/support/bus_test_env.cmake)
ldst_add_test(ldst_bus_e2e_tests LABEL e2e TIMEOUT 90
  SOURCES bus_e2e_test.cpp
  DEPS ldst_messages ldst_sim ldst_bus ldst_io ldst_estimation ldst_cli)
ldst_bus_test_env(ldst_bus_e2e_tests)
ldst_test_paths(ldst_bus_e2e_tests
  kPositioning "$<TARGET_FILE:ldst-positioning>"
  kCalibration "$<TARGET_FILE:ldst-calibration>"
  kIngest "$<TARGET_FILE:ldst-ingest>")
add_dependencies(ldst_bus_e2e_tests ldst-positioning ldst-calibration ldst-ingest)
