# ldst-gateway integration tests: the real gateway process, gRPC clients on 127.0.0.1, a real
# SQLite file in a temp dir, loopback DDS on a random domain per test.
include(${PROJECT_SOURCE_DIR}/tests/support/bus_test_env.cmake)

# Client stubs for grpc.health.v1 and grpc.reflection.v1alpha (Debian ships no .proto for them).
find_package(Protobuf REQUIRED)
add_library(gateway_test_protos STATIC grpc/health/v1/health.proto
                                       grpc/reflection/v1alpha/reflection.proto)
protobuf_generate(TARGET gateway_test_protos LANGUAGE cpp IMPORT_DIRS ${CMAKE_CURRENT_SOURCE_DIR}
                  PROTOC_OUT_DIR ${CMAKE_CURRENT_BINARY_DIR})
protobuf_generate(TARGET gateway_test_protos LANGUAGE grpc GENERATE_EXTENSIONS .grpc.pb.h .grpc.pb.cc
                  PLUGIN "protoc-gen-grpc=${GRPC_CPP_PLUGIN}" IMPORT_DIRS ${CMAKE_CURRENT_SOURCE_DIR}
                  PROTOC_OUT_DIR ${CMAKE_CURRENT_BINARY_DIR})
target_include_directories(gateway_test_protos PUBLIC ${CMAKE_CURRENT_BINARY_DIR})
target_link_libraries(gateway_test_protos PUBLIC ldst_proto)  # protobuf + grpc++

ldst_add_test(gateway_api_test LABEL integration SOURCES gateway_api_test.cpp
  DEPS ldst_proto gateway_test_protos ldst_bus ldst_messages TIMEOUT 120)
ldst_test_paths(gateway_api_test kGateway "$<TARGET_FILE:ldst-gateway>")
add_dependencies(gateway_api_test ldst-gateway)
ldst_bus_test_env(gateway_api_test)

# The store on a real SQLite file (its schema and migrations: gateway_store_schema_test.cpp,
# with tests/data/gateway/store_v5.sql) and the request helpers, linked directly.
ldst_add_test(gateway_store_test LABEL integration
  SOURCES gateway_store_test.cpp gateway_store_schema_test.cpp
  DEPS ldst_gateway_internals TIMEOUT 60)
ldst_test_paths(gateway_store_test kSourceDir "${PROJECT_SOURCE_DIR}")  # tests/data/gateway

# With the real services (built in this tree by services/calibration, positioning, ingest).
if(TARGET ldst-calibration AND TARGET ldst-positioning AND TARGET ldst-ingest)
  ldst_add_test(gateway_flow_test LABEL integration SOURCES gateway_flow_test.cpp
    DEPS ldst_proto ldst_bus ldst_messages ldst_sim TIMEOUT 180)
  ldst_test_paths(gateway_flow_test
    kGateway "$<TARGET_FILE:ldst-gateway>"
    kCalibration "$<TARGET_FILE:ldst-calibration>"
    kPositioning "$<TARGET_FILE:ldst-positioning>"
    kIngest "$<TARGET_FILE:ldst-ingest>")
  add_dependencies(gateway_flow_test ldst-gateway ldst-calibration ldst-positioning ldst-ingest)
  ldst_bus_test_env(gateway_flow_test)
endif()

# The fault test of issue 14: SIGKILLed gateway and calibration service during a simulated run;
# prints "restart_figures: published=... stored=... duplicated=... missing=... catch_up_ms=...".
if(TARGET ldst-calibration AND TARGET ldst-positioning AND TARGET ldst-ingest)
  ldst_add_test(gateway_restart_test LABEL integration SOURCES gateway_restart_test.cpp
    DEPS ldst_proto ldst_bus ldst_messages ldst_sim ldst_sqlite TIMEOUT 240)
  ldst_test_paths(gateway_restart_test
    kGateway "$<TARGET_FILE:ldst-gateway>"
    kCalibration "$<TARGET_FILE:ldst-calibration>"
    kPositioning "$<TARGET_FILE:ldst-positioning>"
    kIngest "$<TARGET_FILE:ldst-ingest>")
  add_dependencies(gateway_restart_test ldst-gateway ldst-calibration ldst-positioning ldst-ingest)
  ldst_bus_test_env(gateway_restart_test)
endif()

# The replay window overrun end to end (site window LDST_REPLAY_WINDOW_S=1 at 4 Hz): a 5 s
# gateway outage leaves a gap record, listed by ListPositionGaps and counted; prints
# "gap_figures: published=... stored=... missing=... gaps=..."; `ldstctl gaps list` prints the
# same records.
if(TARGET ldst-calibration AND TARGET ldst-positioning AND TARGET ldst-ingest)
  ldst_add_test(gateway_gap_test LABEL integration SOURCES gateway_gap_test.cpp
    DEPS ldst_proto ldst_bus ldst_messages ldst_sim TIMEOUT 120)
  ldst_test_paths(gateway_gap_test
    kGateway "$<TARGET_FILE:ldst-gateway>"
    kCalibration "$<TARGET_FILE:ldst-calibration>"
    kPositioning "$<TARGET_FILE:ldst-positioning>"
    kIngest "$<TARGET_FILE:ldst-ingest>"
    kLdstctl "$<TARGET_FILE:ldstctl>")
  add_dependencies(gateway_gap_test ldst-gateway ldst-positioning ldst-ingest ldstctl)
  ldst_bus_test_env(gateway_gap_test)
endif()

# The access policy (issue 11, "Access -> gRPC"): tokens files, identities, per-method roles and
# their coverage of every rpc in proto/ldst/v1/ldst.proto.
ldst_add_test(access_policy_test LABEL integration SOURCES access_policy_test.cpp
  DEPS ldst_gateway_internals TIMEOUT 60)

# The real gateway with TLS, mutual TLS, bearer tokens, roles and the audit log; certificates
# made at test time by deploy/security/make-grpc-certs.sh (openssl).
ldst_add_test(gateway_access_test LABEL integration SOURCES gateway_access_test.cpp
  DEPS ldst_proto ldst_bus TIMEOUT 120)
ldst_test_paths(gateway_access_test kGateway "$<TARGET_FILE:ldst-gateway>")
add_dependencies(gateway_access_test ldst-gateway)
ldst_bus_test_env(gateway_access_test)

# The audit promise (ldst.proto ListAuditRecords): a record for every state-changing rpc on each
# of its outcomes, over gRPC and over the web API (an HTTP client: cpp-httplib, built with the
# flags Debian's library was built with, as web/server.cpp is).
find_package(PkgConfig REQUIRED)
pkg_check_modules(HTTPLIB REQUIRED cpp-httplib)
find_library(HTTPLIB_LIB NAMES cpp-httplib REQUIRED HINTS ${HTTPLIB_LIBRARY_DIRS})
ldst_add_test(gateway_audit_test LABEL integration SOURCES gateway_audit_test.cpp
  DEPS ldst_proto ldst_bus ldst_messages ldst_gateway_internals ${HTTPLIB_LIB} TIMEOUT 120)
target_compile_options(gateway_audit_test PRIVATE ${HTTPLIB_CFLAGS})
ldst_test_paths(gateway_audit_test kGateway "$<TARGET_FILE:ldst-gateway>")
add_dependencies(gateway_audit_test ldst-gateway)
ldst_bus_test_env(gateway_audit_test)

# The web view's live-feed queues and options, linked directly.
ldst_add_test(gateway_web_feed_test LABEL integration SOURCES web_feed_test.cpp
  DEPS ldst_gateway_internals TIMEOUT 30)

# The scale test of issue 25: 200 simulated trackers (two ingest processes) into one
# positioning, calibration and gateway on loopback, the site's window sized for 100; every
# position and reference sighting stored, the 100 beyond the window counted and logged; prints
# "scale_figures: trackers=200 published=... stored=... references_stored=... seconds=...".
# Not in the sanitized builds: 200 trackers at 2x speed is a load figure of the product build
# (about 2 minutes on 2 cores there, 2-5x that under ASan/TSan), and its code paths per tracker
# are those the other integration tests run under the sanitizers.
if(TARGET ldst-calibration AND TARGET ldst-positioning AND TARGET ldst-ingest
   AND NOT LDST_SANITIZE AND NOT LDST_TSAN)
  ldst_add_test(gateway_scale_test LABEL integration SOURCES gateway_scale_test.cpp
    DEPS ldst_proto ldst_bus ldst_messages ldst_sim ldst_sqlite TIMEOUT 360)
  ldst_test_paths(gateway_scale_test
    kGateway "$<TARGET_FILE:ldst-gateway>"
    kCalibration "$<TARGET_FILE:ldst-calibration>"
    kPositioning "$<TARGET_FILE:ldst-positioning>"
    kIngest "$<TARGET_FILE:ldst-ingest>")
  add_dependencies(gateway_scale_test ldst-gateway ldst-calibration ldst-positioning ldst-ingest)
  ldst_bus_test_env(gateway_scale_test)
endif()

# The Prometheus exposition of /metrics (web/prometheus_text.hpp, web/metrics.hpp), linked
# directly: types, names, escaping, histograms, and the gateway's families from a snapshot.
ldst_add_test(gateway_metrics_text_test LABEL unit SOURCES metrics_text_test.cpp
  DEPS ldst_gateway_internals TIMEOUT 30)

# Calibration health (issue 24): a knocked mount makes GetTracker say degraded, with the reason
# ldst-calibration gives.
if(TARGET ldst-calibration AND TARGET ldst-positioning AND TARGET ldst-ingest)
  ldst_add_test(gateway_health_test LABEL integration SOURCES gateway_health_test.cpp
    DEPS ldst_proto ldst_bus ldst_messages ldst_sim TIMEOUT 120)
  ldst_test_paths(gateway_health_test
    kGateway "$<TARGET_FILE:ldst-gateway>"
    kCalibration "$<TARGET_FILE:ldst-calibration>"
    kPositioning "$<TARGET_FILE:ldst-positioning>"
    kIngest "$<TARGET_FILE:ldst-ingest>")
  add_dependencies(gateway_health_test ldst-gateway ldst-calibration)
  ldst_bus_test_env(gateway_health_test)
endif()
