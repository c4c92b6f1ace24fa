# ldst-gateway: the gRPC API (proto/ldst/v1) with an embedded SQLite store, on the DDS bus.
# The logic lives in ldst_gateway (tests and benchmarks link it); main.cpp only wires it.
find_library(GRPCPP_REFLECTION_LIB NAMES grpc++_reflection REQUIRED)
# SHA-256 and constant-time comparison of bearer tokens (access_policy.cpp), feed tickets
# (web/feed_tickets.cpp) and the web view's HTTPS context (web/tls_context.cpp).
find_package(OpenSSL REQUIRED)
# The web view's HTTP server: cpp-httplib (Debian's libcpp-httplib-dev: the header and, as Debian
# builds it, libcpp-httplib.so, with CPPHTTPLIB_OPENSSL_SUPPORT: httplib::SSLServer is in it).
# Its pkg-config flags (TLS, zlib, brotli support) change the
# layout of its classes, so the one file that includes it (web/server.cpp) gets exactly them.
find_package(PkgConfig REQUIRED)
pkg_check_modules(HTTPLIB REQUIRED cpp-httplib)
find_library(HTTPLIB_LIB NAMES cpp-httplib REQUIRED HINTS ${HTTPLIB_LIBRARY_DIRS})

ldst_add_library(ldst_gateway
  SOURCES api_util.cpp convert.cpp position.cpp store.cpp store_gaps.cpp store_audit.cpp gaps.cpp
          store_schema.cpp store_queue.cpp store_positions.cpp store_prune.cpp store_runs.cpp
          store_catalog.cpp
          streams.cpp gateway.cpp options.cpp access_policy.cpp grpc_access.cpp run_request.cpp
          call.cpp tracker_directory.cpp run_registry.cpp request_writer.cpp runs.cpp run_reply.cpp
          activations.cpp position_intake.cpp reference_catalog.cpp bus_endpoints.cpp
          bus_bridge.cpp api_server.cpp tracker_handlers.cpp reference_point_handlers.cpp
          run_handlers.cpp network_runs.cpp calibration_handlers.cpp audit_service.cpp
          web/feed.cpp web/feed_tickets.cpp web/json_api.cpp web/sources.cpp web/server.cpp
          web/tls_context.cpp web/prometheus_text.cpp web/metrics.cpp web/metrics_source.cpp
  DEPS ldst_proto ldst_service ldst_messages ldst_sqlite ldst_io ldst_flags fmt::fmt
       OpenSSL::SSL OpenSSL::Crypto ${GRPCPP_REFLECTION_LIB} ${HTTPLIB_LIB})
# Headers are included as "gateway/...": the folder's parent is the include root, PRIVATE, so no
# other component can include the gateway's internals. The gateway's own main, tests and
# benchmark link ldst_gateway_internals, which adds that include root.
target_include_directories(ldst_gateway PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/..)
set_source_files_properties(web/server.cpp PROPERTIES COMPILE_OPTIONS "${HTTPLIB_CFLAGS}")
add_library(ldst_gateway_internals INTERFACE)
target_include_directories(ldst_gateway_internals INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(ldst_gateway_internals INTERFACE ldst_gateway)

add_executable(ldst-gateway main.cpp)
target_link_libraries(ldst-gateway PRIVATE ldst_gateway_internals)
ldst_target_warnings(ldst-gateway)
