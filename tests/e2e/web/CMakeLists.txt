# The gateway's web view in a real headless browser (web_view_test.py says what it checks):
# Debian's chromium + chromium-driver + python3-selenium against the real network on loopback, the
# page over HTTPS (a test certificate made by deploy/security/make-grpc-certs.sh).
if(DEFINED ENV{LDST_PYTHON} AND NOT LDST_PYTHON)
  set(LDST_PYTHON $ENV{LDST_PYTHON} CACHE FILEPATH "Python with grpcio and grpc_tools")
endif()
set(LDST_PYTHON /usr/bin/python3 CACHE FILEPATH "Python with grpcio and grpc_tools")
set(loopback_xml ${PROJECT_SOURCE_DIR}/deploy/cyclonedds/loopback.xml)

ldst_add_script_test(e2e_web_view
  TARGETS ldst ldstctl ldst-ingest ldst-positioning ldst-calibration ldst-gateway
  COMMAND ${LDST_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/web_view_test.py
          --ldst $<TARGET_FILE:ldst>
          --ldstctl $<TARGET_FILE:ldstctl>
          --ingest $<TARGET_FILE:ldst-ingest>
          --positioning $<TARGET_FILE:ldst-positioning>
          --calibration $<TARGET_FILE:ldst-calibration>
          --gateway $<TARGET_FILE:ldst-gateway>
          --web-root ${PROJECT_SOURCE_DIR}/services/gateway/web/page
          --scenario ${PROJECT_SOURCE_DIR}/deploy/config/scenario-paper12-short.json
          --fast-scenario ${CMAKE_CURRENT_SOURCE_DIR}/scenario-1khz.json
          --certs-script ${PROJECT_SOURCE_DIR}/deploy/security/make-grpc-certs.sh
          --out-dir ${CMAKE_CURRENT_BINARY_DIR}/output)
set_tests_properties(e2e_web_view PROPERTIES
  LABELS e2e
  TIMEOUT 150
  ENVIRONMENT "CYCLONEDDS_URI=file://${loopback_xml}")

# The web view under the gRPC port's rules (web_security_test.py says what it checks): HTTPS
# from the gateway's tls files, no plaintext off loopback, no token in a URL, feed tickets.
# Certificates are made at test time by deploy/security/make-grpc-certs.sh (openssl).
ldst_add_script_test(e2e_web_security
  TARGETS ldst-gateway
  COMMAND ${LDST_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/web_security_test.py
          --gateway $<TARGET_FILE:ldst-gateway>
          --web-root ${PROJECT_SOURCE_DIR}/services/gateway/web/page
          --certs-script ${PROJECT_SOURCE_DIR}/deploy/security/make-grpc-certs.sh)
set_tests_properties(e2e_web_security PROPERTIES
  LABELS e2e
  TIMEOUT 120
  ENVIRONMENT "CYCLONEDDS_URI=file://${loopback_xml}")
