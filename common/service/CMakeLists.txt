# What every service process shares: structured logs, counters, config files, status topic.
ldst_add_library(ldst_service SOURCES log.cpp counters.cpp status.cpp process.cpp matched_writers.cpp sd_notify.cpp
  clock_offset.cpp screen_config.cpp replay_trackers.cpp
  DEPS ldst_bus ldst_io ldst_messages ldst_flags)
# The loopback-only DDS configuration services fall back to (service/process.hpp): the source
# tree's by default; an image or package build points it at the installed copy.
set(LDST_DEFAULT_CYCLONEDDS_URI "file://${PROJECT_SOURCE_DIR}/deploy/cyclonedds/loopback.xml"
    CACHE STRING "CYCLONEDDS_URI the services use when it is unset (must be loopback-only)")
# Only process.cpp reads it: the library's other objects stay free of the path (ccache hits in
# any clone).
set_source_files_properties(process.cpp PROPERTIES COMPILE_DEFINITIONS
  LDST_DEFAULT_CYCLONEDDS_URI="${LDST_DEFAULT_CYCLONEDDS_URI}")
