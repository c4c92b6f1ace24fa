ldst_add_test(ldst_service_unit_tests LABEL unit TIMEOUT 30
  SOURCES clock_offset_test.cpp dds_peers_test.cpp sd_notify_test.cpp host_env_test.cpp
          installed_data_test.cpp
  DEPS ldst_service)
