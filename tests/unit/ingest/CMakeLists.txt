# Unit tests of the ingest service's library (no DDS): LDS line parser, pose/range aligner,
# NMEA -> pose assembly on the real logs of tests/data/nmea, config and flag parsing.
if(TARGET ldst_ingest)
  ldst_add_test(ingest_unit_test LABEL unit TIMEOUT 120
    SOURCES lds_line_test.cpp aligner_test.cpp nmea_pose_test.cpp ingest_config_test.cpp
            fusion_test.cpp recording_test.cpp rangefinder_sentence_test.cpp
    DEPS ldst_ingest)
  # Fallback for tests/data/nmea when LDST_SOURCE_DIR is not set (as tests/unit/nmea does).
  ldst_test_paths(ingest_unit_test kSourceDir "${PROJECT_SOURCE_DIR}")
endif()
