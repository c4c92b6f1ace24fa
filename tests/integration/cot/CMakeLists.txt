# ldst-cot end to end on loopback: ldst-ingest (paper:12 simulator) -> ldst-positioning ->
# ldst-gateway, and ldst-cot sending to a UDP and a TCP receiver of the test on 127.0.0.1. Every
# event is validated against tests/data/cot/event.xsd with libxml2; its numbers are checked
# against the gateway's QueryTargetPositions and the test's own Observation reader.
include(${PROJECT_SOURCE_DIR}/tests/support/bus_test_env.cmake)
find_package(LibXml2 REQUIRED)
if(TARGET ldst-positioning AND TARGET ldst-ingest AND TARGET ldst-gateway AND TARGET ldst-cot)
  ldst_add_test(cot_flow_test LABEL integration SOURCES cot_flow_test.cpp
    DEPS ldst_proto ldst_bus ldst_messages ldst_sim LibXml2::LibXml2 Eigen3::Eigen TIMEOUT 180)
  ldst_test_paths(cot_flow_test
    kGateway "$<TARGET_FILE:ldst-gateway>"
    kCalibration "$<TARGET_FILE:ldst-calibration>"
    kPositioning "$<TARGET_FILE:ldst-positioning>"
    kIngest "$<TARGET_FILE:ldst-ingest>"
    kCot "$<TARGET_FILE:ldst-cot>")
  add_dependencies(cot_flow_test ldst-gateway ldst-positioning ldst-ingest ldst-cot)
  ldst_bus_test_env(cot_flow_test)
endif()
