# Hostile input against the real services (issue 11, "Bad input"): the hostile-peer test on a
# random loopback DDS domain, and the gRPC bad-input test against a real gateway on 127.0.0.1.
include(${PROJECT_SOURCE_DIR}/tests/support/bus_test_env.cmake)
find_package(CycloneDDS 0.10 REQUIRED)

# The raw writer of over-bound ids: its own copy of the Observation type with wider strings, in
# its own process (the generated C names clash with idl/ldst.idl's in one binary).
idlc_generate(TARGET overbound_observation_gen FILES ${CMAKE_CURRENT_SOURCE_DIR}/overbound_observation.idl)
get_target_property(overbound_sources overbound_observation_gen INTERFACE_SOURCES)
add_executable(overbound_publisher overbound_publisher.c ${overbound_sources})
add_dependencies(overbound_publisher overbound_observation_gen)
target_include_directories(overbound_publisher PRIVATE ${CMAKE_CURRENT_BINARY_DIR})
target_link_libraries(overbound_publisher PRIVATE CycloneDDS::ddsc)
set_target_properties(overbound_publisher PROPERTIES C_STANDARD 11)

if(TARGET ldst-calibration AND TARGET ldst-positioning AND TARGET ldst-gateway)
  ldst_add_test(hostile_peer_test LABEL integration TIMEOUT 90
    SOURCES hostile_peer_test.cpp
    DEPS ldst_messages ldst_bus ldst_proto)
  ldst_bus_test_env(hostile_peer_test)
  ldst_test_paths(hostile_peer_test
    kGateway "$<TARGET_FILE:ldst-gateway>"
    kCalibration "$<TARGET_FILE:ldst-calibration>"
    kPositioning "$<TARGET_FILE:ldst-positioning>"
    kOverboundPublisher "$<TARGET_FILE:overbound_publisher>")
  add_dependencies(hostile_peer_test ldst-gateway ldst-calibration ldst-positioning
                   overbound_publisher)
endif()

if(TARGET ldst-gateway AND TARGET ldstctl)
  ldst_add_test(grpc_bad_input_test LABEL integration TIMEOUT 120
    SOURCES grpc_bad_input_test.cpp
    DEPS ldst_proto ldst_bus ldst_messages fmt::fmt)
  ldst_bus_test_env(grpc_bad_input_test)
  ldst_test_paths(grpc_bad_input_test
    kGateway "$<TARGET_FILE:ldst-gateway>"
    kLdstctl "$<TARGET_FILE:ldstctl>")
  add_dependencies(grpc_bad_input_test ldst-gateway ldstctl)
endif()
