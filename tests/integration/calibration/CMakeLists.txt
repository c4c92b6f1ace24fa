# ldst-calibration as a real process on loopback DDS, with a real SQLite file.
include(${PROJECT_SOURCE_DIR}/tests/support/bus_test_env.cmake)
ldst_add_test(ldst_calibration_integration_tests LABEL integration TIMEOUT 60
  SOURCES calibration_test.cpp
  DEPS ldst_messages ldst_sim ldst_bus ldst_estimation ldst_io ldst_sqlite)
ldst_bus_test_env(ldst_calibration_integration_tests)
ldst_test_paths(ldst_calibration_integration_tests kCalibration "$<TARGET_FILE:ldst-calibration>")
add_dependencies(ldst_calibration_integration_tests ldst-calibration)
