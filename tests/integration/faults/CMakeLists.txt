include(${PROJECT_SOURCE_DIR}/tests/support/bus_test_env.cmake)
# Fault injection of issue 11 with the real service processes on loopback (label integration):
# faults_store_test: corrupt/foreign database files, a full disk (tmpfs; needs root).
# faults_kill_test: each service SIGKILLed and restarted during a steady simulated run.
if(TARGET ldst-gateway AND TARGET ldst-calibration AND TARGET ldst-positioning AND
   TARGET ldst-ingest)
  set(ldst_fault_binaries
    kGateway "$<TARGET_FILE:ldst-gateway>"
    kCalibration "$<TARGET_FILE:ldst-calibration>"
    kPositioning "$<TARGET_FILE:ldst-positioning>"
    kIngest "$<TARGET_FILE:ldst-ingest>")
  ldst_add_test(faults_store_test LABEL integration SOURCES faults_store_test.cpp
    DEPS ldst_proto ldst_bus ldst_messages ldst_sqlite TIMEOUT 90)
  ldst_test_paths(faults_store_test ${ldst_fault_binaries})
  add_dependencies(faults_store_test ldst-gateway ldst-calibration)
  ldst_bus_test_env(faults_store_test)
endif()

if(TARGET ldst-gateway AND TARGET ldst-calibration AND TARGET ldst-positioning AND
   TARGET ldst-ingest)
  ldst_add_test(faults_kill_test LABEL integration SOURCES faults_kill_test.cpp
    DEPS ldst_proto ldst_bus ldst_messages ldst_sim ldst_sqlite TIMEOUT 150)
  ldst_test_paths(faults_kill_test ${ldst_fault_binaries})
  add_dependencies(faults_kill_test ldst-gateway ldst-calibration ldst-positioning ldst-ingest)
  ldst_bus_test_env(faults_kill_test)
endif()
