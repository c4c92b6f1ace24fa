# DDS Security end to end (LABEL e2e): the PKI of deploy/security/make-pki.sh made at test time,
# deploy/cyclonedds/secure.xml over loopback, the real services as their own identities, and
# ddssec_intruder trying to publish what it must not (ddssec_e2e_test.cpp says what is checked).
if(NOT TARGET ldst-ingest OR NOT TARGET ldst-positioning OR NOT TARGET ldst-calibration)
  message(STATUS "tests/e2e/ddssec: ldst-ingest, ldst-positioning or ldst-calibration missing; not built")
  return()
endif()
include(${PROJECT_SOURCE_DIR}/tests/support/bus_test_env.cmake)

add_executable(ddssec_intruder ddssec_intruder.cpp)
target_link_libraries(ddssec_intruder PRIVATE ldst_messages ldst_sim ldst_bus ldst_flags)
ldst_target_warnings(ddssec_intruder)

ldst_add_test(ldst_ddssec_e2e_tests LABEL e2e TIMEOUT 150
  SOURCES ddssec_e2e_test.cpp
  DEPS ldst_messages ldst_sim ldst_bus)
ldst_bus_test_env(ldst_ddssec_e2e_tests)
ldst_test_paths(ldst_ddssec_e2e_tests
  kSourceDir "${PROJECT_SOURCE_DIR}"
  kPositioning "$<TARGET_FILE:ldst-positioning>"
  kCalibration "$<TARGET_FILE:ldst-calibration>"
  kIngest "$<TARGET_FILE:ldst-ingest>"
  kDdssecIntruder "$<TARGET_FILE:ddssec_intruder>")
add_dependencies(ldst_ddssec_e2e_tests ldst-positioning ldst-calibration ldst-ingest ddssec_intruder)
