# ldst-ingest: the sensor-ingest process (NMEA + LDS over UDP/TCP/serial/file, simulator, replay,
# recordings). Two libraries:
#   ldst_ingest_core  no DDS: parsers, the per-stream aligner, the sensor pipeline, recordings,
#                     the tracker config; `ldst observations` links it too.
#   ldst_ingest       the service: bus outputs, runners, the poll loop, the command line.
# main.cpp only wires flags, logs and the service.
ldst_add_library(ldst_ingest_core
  SOURCES lds_line.cpp line_framer.cpp rangefinder_sentence.cpp pointing_check.cpp
          stream_interpolation.cpp aligner.cpp nmea_pose.cpp transport.cpp
          config_checks.cpp transport_config_json.cpp sensor_config_json.cpp
          tracker_config_json.cpp ingest_counters.cpp sensor_pipeline.cpp recording.cpp
          geoid_cache.cpp recording_observations.cpp
  DEPS ldst_nmea ldst_sim ldst_io ldst_geodesy ldst_model fmt::fmt)
target_include_directories(ldst_ingest_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(ldst_ingest_core PRIVATE LDST_VERSION="${PROJECT_VERSION}")

ldst_add_library(ldst_ingest
  SOURCES ingest_config.cpp command_line.cpp help_text.cpp bus_outputs.cpp tracker_output.cpp
          session_runner.cpp sensor_runner.cpp recorded_runner.cpp ingest_service.cpp
  DEPS ldst_ingest_core ldst_service ldst_cli ldst_messages CLI11::CLI11 fmt::fmt)
target_include_directories(ldst_ingest PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})

add_executable(ldst-ingest main.cpp)
target_link_libraries(ldst-ingest PRIVATE ldst_ingest)
ldst_target_warnings(ldst-ingest)
