ldst_add_library(ldst_cli
  SOURCES scenario_json.cpp reproduce_runs.cpp reproduce_nees.cpp reproduce.cpp commands.cpp
          observations_command.cpp network_command.cpp network_untagged.cpp network_reproduce.cpp
          network_reproduce_runs.cpp network_reproduce_cases.cpp network_reproduce_figures.cpp
  DEPS ldst_estimation ldst_sim ldst_io ldst_plot ldst_flags ldst_report fmt::fmt ldst_ingest_core
       CLI11::CLI11)
target_include_directories(ldst_cli PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
add_executable(ldst main.cpp)
target_link_libraries(ldst PRIVATE ldst_cli)
ldst_target_warnings(ldst)
