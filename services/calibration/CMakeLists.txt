# ldst-calibration: reference sightings + catalog (SQLite) -> CalibrationParameters, answering
# CalibrationRequests (see calibration_service.hpp). Logic in ldst_calibration; main.cpp wires it.
ldst_add_library(ldst_calibration
  SOURCES calibration_store.cpp calibration_run.cpp calibration_config.cpp calibration_service.cpp
          calibration_requests.cpp calibration_network.cpp network_run.cpp health_monitor.cpp
  DEPS ldst_service ldst_messages ldst_bus ldst_estimation ldst_report ldst_sqlite fmt::fmt)
target_include_directories(ldst_calibration PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})

add_executable(ldst-calibration main.cpp)
target_link_libraries(ldst-calibration PRIVATE ldst_calibration ldst_flags)
ldst_target_warnings(ldst-calibration)
