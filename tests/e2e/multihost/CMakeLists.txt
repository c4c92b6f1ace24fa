# The three-host test (multihost_test.py says what it checks): trk-a, trk-b and central made of
# network namespaces on a private bridge, unicast DDS discovery, every process in its host.
# Needs root (ip netns); skipped (exit 77) with the reason where namespaces cannot be made.
set(LDST_PYTHON /usr/bin/python3 CACHE FILEPATH "Python with grpcio and grpc_tools")
ldst_add_script_test(e2e_multihost
  TARGETS ldst ldstctl ldst-probe ldst-ingest ldst-positioning ldst-calibration ldst-gateway
  COMMAND ${LDST_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/multihost_test.py
          --build-dir ${PROJECT_BINARY_DIR} --repo ${PROJECT_SOURCE_DIR})
# RUN_SERIAL: its processes and timings should not compete with other DDS tests on 2 cores.
set_tests_properties(e2e_multihost PROPERTIES
  LABELS e2e
  TIMEOUT 300
  RUN_SERIAL TRUE
  SKIP_RETURN_CODE 77)
