# The libFuzzer targets of issue 11 (docs/reliability.md "Bad input", tests/fuzz/README.md).
#   LDST_FUZZ=ON (clang): each target is an executable <name>_fuzz linked with -fsanitize=fuzzer;
#                         the target ldst_fuzz_targets builds them all (deploy/fuzz.sh runs them).
#   otherwise:            each target's entry point is linked with replay_main.cpp as
#                         <name>_fuzz_replay, and the ctest test fuzz_replay_<name> (label unit)
#                         runs every file of corpus/<name>/ through it: the seeds and the kept
#                         crash inputs are regression cases in every build, ASan's included.
# A target whose libraries this build does not have (LDST_UNIT_ONLY) is left out.
if(LDST_FUZZ)
  add_custom_target(ldst_fuzz_targets)
else()
  add_library(ldst_fuzz_replay_main OBJECT replay_main.cpp)
  target_include_directories(ldst_fuzz_replay_main PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  ldst_target_warnings(ldst_fuzz_replay_main)
endif()

# ldst_add_fuzz_target(NAME SOURCES ... [FROM_SOURCES ...] [INCLUDES_OF lib ...] DEPS ...)
#   FROM_SOURCES: files of a component (paths from the repo root) compiled into the target
#   itself, with the include folders of the INCLUDES_OF libraries but without linking them:
#   a config reader then costs its own few files, not its whole service library (DDS, solvers,
#   gRPC), which keeps the clang build of the CI fuzz stage small.
function(ldst_add_fuzz_target name)
  cmake_parse_arguments(ARG "" "" "SOURCES;FROM_SOURCES;INCLUDES_OF;DEPS" ${ARGN})
  foreach(dep ${ARG_DEPS} ${ARG_INCLUDES_OF})
    if(NOT TARGET ${dep})
      return()
    endif()
  endforeach()
  list(TRANSFORM ARG_FROM_SOURCES PREPEND ${PROJECT_SOURCE_DIR}/)
  if(LDST_FUZZ)
    set(exe ${name}_fuzz)
    add_executable(${exe} ${ARG_SOURCES} ${ARG_FROM_SOURCES})
    target_link_options(${exe} PRIVATE -fsanitize=fuzzer)
    add_dependencies(ldst_fuzz_targets ${exe})
  else()
    set(exe ${name}_fuzz_replay)
    add_executable(${exe} ${ARG_SOURCES} ${ARG_FROM_SOURCES} $<TARGET_OBJECTS:ldst_fuzz_replay_main>)
    add_test(NAME fuzz_replay_${name} COMMAND ${exe} ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name})
    set_tests_properties(fuzz_replay_${name} PROPERTIES LABELS unit TIMEOUT 60)
  endif()
  target_include_directories(${exe} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  foreach(lib ${ARG_INCLUDES_OF})
    target_include_directories(${exe} PRIVATE $<TARGET_PROPERTY:${lib},INCLUDE_DIRECTORIES>)
  endforeach()
  target_link_libraries(${exe} PRIVATE ${ARG_DEPS})
  ldst_target_warnings(${exe})
endfunction()

# What a service's config reader calls in common/service (the observations screen, log levels).
set(service_config_sources common/service/screen_config.cpp common/service/log.cpp)

ldst_add_fuzz_target(nmea_sentence SOURCES nmea_sentence_fuzz.cpp DEPS ldst_nmea)
ldst_add_fuzz_target(nmea_stream SOURCES nmea_stream_fuzz.cpp DEPS ldst_nmea)
ldst_add_fuzz_target(lds_line SOURCES lds_line_fuzz.cpp DEPS ldst_ingest_core)
ldst_add_fuzz_target(rangefinder_sentence SOURCES rangefinder_sentence_fuzz.cpp DEPS ldst_ingest_core)
ldst_add_fuzz_target(observations_csv SOURCES observations_csv_fuzz.cpp DEPS ldst_io)
ldst_add_fuzz_target(references_csv SOURCES references_csv_fuzz.cpp DEPS ldst_io)
ldst_add_fuzz_target(json SOURCES json_fuzz.cpp DEPS ldst_io)
ldst_add_fuzz_target(scenario SOURCES scenario_fuzz.cpp
  FROM_SOURCES services/ldst/scenario_json.cpp
  INCLUDES_OF ldst_cli DEPS ldst_sim ldst_io)
ldst_add_fuzz_target(ingest_config SOURCES ingest_config_fuzz.cpp
  FROM_SOURCES services/ingest/ingest_config.cpp services/ldst/scenario_json.cpp
               common/service/log.cpp
  INCLUDES_OF ldst_ingest DEPS ldst_ingest_core fmt::fmt)
ldst_add_fuzz_target(positioning_config SOURCES positioning_config_fuzz.cpp
  FROM_SOURCES services/positioning/positioning_config.cpp ${service_config_sources}
  INCLUDES_OF ldst_positioning DEPS ldst_idl ldst_io ldst_model fmt::fmt)
ldst_add_fuzz_target(calibration_config SOURCES calibration_config_fuzz.cpp
  FROM_SOURCES services/calibration/calibration_config.cpp ${service_config_sources}
  INCLUDES_OF ldst_calibration DEPS ldst_idl ldst_io ldst_model ldst_estimation fmt::fmt)
ldst_add_fuzz_target(gateway_config SOURCES gateway_config_fuzz.cpp DEPS ldst_gateway_internals)
ldst_add_fuzz_target(grpc_requests SOURCES grpc_requests_fuzz.cpp
  FROM_SOURCES services/gateway/api_util.cpp services/gateway/convert.cpp
  INCLUDES_OF ldst_gateway DEPS ldst_proto ldst_bus ldst_io ldst_model fmt::fmt)
