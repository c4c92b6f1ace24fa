# ldstctl: the command-line gRPC client of the gateway. Logic in ldstctl_lib (tested), main.cpp
# only wires it to the process.
find_package(Threads REQUIRED)
ldst_add_library(ldstctl_lib
  SOURCES options.cpp connection.cpp exit_codes.cpp output.cpp progress.cpp interrupt.cpp
          command.cpp trackers.cpp reference_points.cpp runs.cpp calibrations.cpp positions.cpp
          health.cpp audit.cpp gaps.cpp ldstctl.cpp run_flags.cpp network_runs.cpp
  DEPS ldst_proto ldst_io ldst_flags fmt::fmt Threads::Threads)
target_include_directories(ldstctl_lib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
add_executable(ldstctl main.cpp)
target_link_libraries(ldstctl PRIVATE ldstctl_lib)
ldst_target_warnings(ldstctl)
