# Google Benchmark harnesses for the core libraries (positioning throughput, calibration cost).
# Run in a Release build: ./core_bench [--benchmark_filter=...]
find_package(benchmark REQUIRED)

add_executable(core_bench core_bench.cpp)
target_link_libraries(core_bench PRIVATE ldst_estimation ldst_sim benchmark::benchmark)
ldst_target_warnings(core_bench)

# Smoke run: proves the harness still builds and runs (the small cases only, a few seconds).
add_test(NAME core_bench_smoke
         COMMAND core_bench --benchmark_min_time=0.01 "--benchmark_filter=10$|LocateTarget$")
set_tests_properties(core_bench_smoke PROPERTIES LABELS integration TIMEOUT 120)

# bus_bench: observations/s and latency through the real ldst-positioning process on loopback
# DDS, printed beside ddsperf's raw figures. Run by hand: ./bus_bench [--duration-s 30] ...
if(TARGET ldst-positioning)
  include(${PROJECT_SOURCE_DIR}/tests/support/bus_test_env.cmake)
  add_executable(bus_bench bus_bench.cpp)
  target_link_libraries(bus_bench PRIVATE ldst_messages ldst_sim ldst_bus ldst_flags GTest::gtest
                                          fmt::fmt)
  ldst_test_paths(bus_bench
    kBusLoopbackUri "file://${LDST_BUS_LOOPBACK_XML}"
    kPositioning "$<TARGET_FILE:ldst-positioning>")
  add_dependencies(bus_bench ldst-positioning)
  ldst_target_warnings(bus_bench)
  # Smoke run: the harness still builds and runs (seconds, tiny rates; no figures judged).
  add_test(NAME bus_bench_smoke
           COMMAND bus_bench --duration-s 1 --throughput-rates 2000 --trackers 2 --rates 500
                   --latency-s 1 --ddsperf-s 1)
  set_tests_properties(bus_bench_smoke PROPERTIES LABELS integration TIMEOUT 60
                       ENVIRONMENT "CYCLONEDDS_URI=file://${LDST_BUS_LOOPBACK_XML}")
endif()

# grpc_bench: the gateway through its gRPC API (in-process ldst_gateway, ldst-calibration as a
# child): store inserts, paginated query throughput over 1 M positions, a sustained DDS stream
# into the store, and the calibration run round trip. Run by hand: ./grpc_bench [--positions N]
if(TARGET ldst_gateway AND TARGET ldst-calibration)
  include(${PROJECT_SOURCE_DIR}/tests/support/bus_test_env.cmake)
  add_executable(grpc_bench grpc_bench.cpp)
  target_link_libraries(grpc_bench PRIVATE ldst_gateway_internals ldst_sim ldst_flags GTest::gtest)
  ldst_test_paths(grpc_bench
    kBusLoopbackUri "file://${LDST_BUS_LOOPBACK_XML}"
    kCalibration "$<TARGET_FILE:ldst-calibration>")
  add_dependencies(grpc_bench ldst-calibration)
  ldst_target_warnings(grpc_bench)
  # Smoke run: the harness still builds and runs (small sizes, seconds; no figures judged).
  add_test(NAME grpc_bench_smoke
           COMMAND grpc_bench --positions 20000 --stream-positions 5000 --stream-seconds 0.2
                   --sightings 200 --runs 2)
  set_tests_properties(grpc_bench_smoke PROPERTIES LABELS integration TIMEOUT 90
                       ENVIRONMENT "CYCLONEDDS_URI=file://${LDST_BUS_LOOPBACK_XML}")
endif()

# bus_bench secured vs plain (bus_bench_secure.py: a DDS Security PKI at test time, both runs,
# the comparison table). Run by hand for figures; the smoke run proves the secured path runs.
if(TARGET bus_bench)
  if(NOT LDST_PYTHON)
    set(LDST_PYTHON /usr/bin/python3 CACHE FILEPATH "Python with grpcio and grpc_tools")
  endif()
  add_test(NAME bus_bench_secure_smoke
           COMMAND ${LDST_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/bus_bench_secure.py
                   --build-dir ${PROJECT_BINARY_DIR} --
                   --duration-s 1 --throughput-rates 2000 --trackers 2 --rates 500 --latency-s 1
                   --ddsperf-s 1)
  set_tests_properties(bus_bench_secure_smoke PROPERTIES LABELS integration TIMEOUT 90)
endif()

# load_bench (issue 11, "Load"): a 10x burst (burst) or a long run (soak) through the real
# ldst-positioning and ldst-gateway with a stream client and periodic queries; every queue's
# drops, VmRSS before/peak/after, the latency's recovery. Run by hand:
#   ./load_bench burst            (1 kHz, 10 kHz for 10 s, 1 kHz)
#   ./load_bench soak --minutes 30
if(TARGET ldst-positioning AND TARGET ldst-gateway)
  include(${PROJECT_SOURCE_DIR}/tests/support/bus_test_env.cmake)
  add_executable(load_bench load_bench.cpp)
  target_link_libraries(load_bench PRIVATE ldst_messages ldst_bus ldst_flags ldst_proto fmt::fmt GTest::gtest)
  ldst_test_paths(load_bench
    kBusLoopbackUri "file://${LDST_BUS_LOOPBACK_XML}"
    kPositioning "$<TARGET_FILE:ldst-positioning>"
    kGateway "$<TARGET_FILE:ldst-gateway>")
  add_dependencies(load_bench ldst-positioning ldst-gateway)
  ldst_target_warnings(load_bench)
  # CI variant (bounded, ~20 s): a 10x burst of 3 s at 500 Hz; fails if a drop of any queue is
  # not counted (an observation neither received nor counted) or a query fails.
  add_test(NAME load_bench_burst_short
           COMMAND load_bench burst --base-hz 500 --factor 10 --before-s 2 --burst-s 3 --after-s 5
                   --query-period-s 1)
  set_tests_properties(load_bench_burst_short PROPERTIES LABELS integration TIMEOUT 90
                       ENVIRONMENT "CYCLONEDDS_URI=file://${LDST_BUS_LOOPBACK_XML}")
endif()

# health_bench (issue 24): calibration health's detection delay (sightings) and false-alarm rate
# per hour over seeded simulated runs. Run by hand: ./health_bench [--runs 200] [--minutes 30]
add_executable(health_bench health_bench.cpp)
target_link_libraries(health_bench PRIVATE ldst_estimation ldst_sim ldst_flags fmt::fmt)
target_include_directories(health_bench PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
ldst_target_warnings(health_bench)
# Smoke run: the harness still builds and runs (a few runs, seconds; no figures judged).
add_test(NAME health_bench_smoke COMMAND health_bench --runs 3 --minutes 2)
set_tests_properties(health_bench_smoke PROPERTIES LABELS integration TIMEOUT 60)

# association_bench (issue 24): targets of opportunity over seeded untagged sessions;
# correctness, per-run counts, parameter RMS against the tagged solve, NEES. Run by hand:
#   ./association_bench [--runs 100] [--spacings 10,20,50,100,200]
add_executable(association_bench association_bench.cpp
                                 ${PROJECT_SOURCE_DIR}/tests/support/untagged_case.cpp)
target_include_directories(association_bench PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
target_link_libraries(association_bench PRIVATE ldst_estimation ldst_sim fmt::fmt)
ldst_target_warnings(association_bench)
# Smoke run: the harness builds and runs (2 runs; the goals are judged by the unit test and by
# hand at 100 runs, not here).
add_test(NAME association_bench_smoke COMMAND association_bench --runs 2 --spacings 20 --check 0)
set_tests_properties(association_bench_smoke PROPERTIES LABELS integration TIMEOUT 120)
