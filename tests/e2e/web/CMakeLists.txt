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

# /metrics scraped by a real Prometheus (metrics_prometheus_test.py says what it checks):
# Debian's prometheus (deploy/install-deps.sh) on 127.0.0.1, HTTPS with a viewer's token.
find_program(LDST_PROMETHEUS prometheus)
find_program(LDST_PROMTOOL promtool)
if(NOT LDST_PROMETHEUS OR NOT LDST_PROMTOOL)
  set(LDST_PROMETHEUS prometheus)  # the test then fails naming it: run deploy/install-deps.sh
  set(LDST_PROMTOOL promtool)
endif()
ldst_add_script_test(e2e_metrics_prometheus
  TARGETS ldst-ingest ldst-positioning ldst-gateway
  COMMAND ${LDST_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/metrics_prometheus_test.py
          --ingest $<TARGET_FILE:ldst-ingest>
          --positioning $<TARGET_FILE:ldst-positioning>
          --gateway $<TARGET_FILE:ldst-gateway>
          --web-root ${PROJECT_SOURCE_DIR}/services/gateway/web/page
          --scenario ${CMAKE_CURRENT_SOURCE_DIR}/scenario-1khz.json
          --certs-script ${PROJECT_SOURCE_DIR}/deploy/security/make-grpc-certs.sh
          --rules ${PROJECT_SOURCE_DIR}/deploy/prometheus/ldst-alerts.yml
          --prometheus ${LDST_PROMETHEUS})
set_tests_properties(e2e_metrics_prometheus PROPERTIES
  LABELS e2e
  TIMEOUT 120
  ENVIRONMENT "CYCLONEDDS_URI=file://${loopback_xml}")

# The example alert rules and scrape config of deploy/prometheus: promtool check rules, the
# rules' own unit test (promtool test rules ldst-alerts.test.yml) and check config (syntax
# only: its token and CA files are the site's).
add_test(NAME deploy_prometheus_rules
  COMMAND sh -c "${LDST_PROMTOOL} check rules ldst-alerts.yml && ${LDST_PROMTOOL} test rules ldst-alerts.test.yml && ${LDST_PROMTOOL} check config --syntax-only prometheus.yml"
  WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}/deploy/prometheus)
set_tests_properties(deploy_prometheus_rules PROPERTIES LABELS unit TIMEOUT 30)
