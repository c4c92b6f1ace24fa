# The gRPC API end to end from Python: the client is generated at test time from
# proto/ldst/v1/ldst.proto with Debian's python3-grpc-tools; the test starts the real ingest
# (simulated paper:12), positioning, calibration and gateway on loopback (own DDS domain, temp
# databases) and runs the whole flow (api_e2e_test.py says what it checks).
# The interpreter: LDST_PYTHON (environment or cache), else /usr/bin/python3 — Debian's, which has
# python3-grpcio; a pyenv python3 has not. A missing module fails the test, it never skips.
if(DEFINED ENV{LDST_PYTHON} AND NOT LDST_PYTHON)
  set(LDST_PYTHON $ENV{LDST_PYTHON} CACHE FILEPATH "Python with grpcio and grpc_tools")
endif()
set(LDST_PYTHON /usr/bin/python3 CACHE FILEPATH "Python with grpcio and grpc_tools")

set(loopback_xml ${PROJECT_SOURCE_DIR}/deploy/cyclonedds/loopback.xml)
# Not built (yet): a failing test that says so, not a silent gap.
ldst_add_script_test(e2e_python_api
  TARGETS ldst ldst-ingest ldst-positioning ldst-calibration ldst-gateway
  COMMAND ${LDST_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/api_e2e_test.py
          --ldst $<TARGET_FILE:ldst>
          --ingest $<TARGET_FILE:ldst-ingest>
          --positioning $<TARGET_FILE:ldst-positioning>
          --calibration $<TARGET_FILE:ldst-calibration>
          --gateway $<TARGET_FILE:ldst-gateway>
          --proto-dir ${PROJECT_SOURCE_DIR}/proto
          --loopback-xml ${loopback_xml})
set_tests_properties(e2e_python_api PROPERTIES
  LABELS e2e
  TIMEOUT 90
  ENVIRONMENT "CYCLONEDDS_URI=file://${loopback_xml};LDST_SOURCE_DIR=${PROJECT_SOURCE_DIR}")

# The same Python client with TLS, mutual TLS and bearer tokens against the real gateway
# (certificates made at test time by deploy/security/make-grpc-certs.sh).
ldst_add_script_test(e2e_python_access
  TARGETS ldst-gateway
  COMMAND ${LDST_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/api_access_test.py
          --gateway $<TARGET_FILE:ldst-gateway>
          --proto-dir ${PROJECT_SOURCE_DIR}/proto
          --certs-script ${PROJECT_SOURCE_DIR}/deploy/security/make-grpc-certs.sh
          --loopback-xml ${loopback_xml})
set_tests_properties(e2e_python_access PROPERTIES
  LABELS e2e
  TIMEOUT 90
  ENVIRONMENT "CYCLONEDDS_URI=file://${loopback_xml};LDST_SOURCE_DIR=${PROJECT_SOURCE_DIR}")

# A network calibration run (issue 13) through the services and the API: three simulated
# trackers (three ldst-ingest), positioning, calibration and the gateway on loopback; the run
# succeeds and every tracker's error at ~1 km drops; a run with a tracker without sightings fails
# and changes no calibration (network_e2e_test.py says what it checks). About 40 s.
ldst_add_script_test(e2e_python_network
  TARGETS ldst-ingest ldst-positioning ldst-calibration ldst-gateway ldstctl
  COMMAND ${LDST_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/network_e2e_test.py
          --ingest $<TARGET_FILE:ldst-ingest>
          --positioning $<TARGET_FILE:ldst-positioning>
          --calibration $<TARGET_FILE:ldst-calibration>
          --gateway $<TARGET_FILE:ldst-gateway>
          --ldstctl $<TARGET_FILE:ldstctl>
          --proto-dir ${PROJECT_SOURCE_DIR}/proto
          --loopback-xml ${loopback_xml})
set_tests_properties(e2e_python_network PROPERTIES
  LABELS e2e
  TIMEOUT 90
  ENVIRONMENT "CYCLONEDDS_URI=file://${loopback_xml};LDST_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
