# ldst-ingest as a real process: sim session over DDS vs `ldst simulate`, NMEA logs (file, UDP)
# vs gpsd's decoding, LDS over TCP and a pty, NMEA + LDS -> Observations, bad config, signals;
# rangefinder sentences (TruPulse, LaserAce) -> ldst-positioning positions equal to LDS lines'.
# Loopback-only Cyclone configuration; a DDS domain per test process.
if(TARGET ldst-ingest AND TARGET ldst AND TARGET ldst-positioning)
  include(${PROJECT_SOURCE_DIR}/tests/support/bus_test_env.cmake)
  ldst_add_test(ingest_integration_test LABEL integration TIMEOUT 120
    SOURCES ingest_integration_test.cpp record_replay_test.cpp rangefinder_test.cpp
    DEPS ldst_ingest)
  ldst_bus_test_env(ingest_integration_test)
  ldst_test_paths(ingest_integration_test
    kIngest "$<TARGET_FILE:ldst-ingest>"
    kLdst "$<TARGET_FILE:ldst>"
    kPositioning "$<TARGET_FILE:ldst-positioning>"
    kSourceDir "${PROJECT_SOURCE_DIR}")
  add_dependencies(ingest_integration_test ldst-ingest ldst ldst-positioning)
endif()
