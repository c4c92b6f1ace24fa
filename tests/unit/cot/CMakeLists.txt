# The CoT event writer (services/cot/cot_event), the per-uid rate limit and the config file; every written event
# is validated against tests/data/cot/event.xsd with libxml2.
find_package(LibXml2 REQUIRED)
ldst_add_test(ldst_cot_unit_tests LABEL unit TIMEOUT 30
  SOURCES cot_event_test.cpp cot_config_test.cpp
  DEPS ldst_cot LibXml2::LibXml2)
target_include_directories(ldst_cot_unit_tests PRIVATE ${PROJECT_SOURCE_DIR}/services/cot)
