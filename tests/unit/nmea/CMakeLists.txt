ldst_add_test(nmea_test LABEL unit
  SOURCES nmea_sentences_test.cpp nmea_stream_test.cpp nmea_geoid_test.cpp nmea_logs_test.cpp
          nmea_fuzz_test.cpp
  DEPS ldst_nmea)
# Fallback for tests/data/nmea when LDST_SOURCE_DIR is not set (running the binary by hand).
ldst_test_paths(nmea_test kSourceDir "${PROJECT_SOURCE_DIR}")
