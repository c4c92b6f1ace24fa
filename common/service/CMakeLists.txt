# What every service process shares: structured logs, counters, config files, status topic.
ldst_add_library(ldst_service SOURCES log.cpp counters.cpp status.cpp process.cpp dds_peers.cpp matched_writers.cpp sd_notify.cpp
  clock_offset.cpp screen_config.cpp installed_data.cpp host_env.cpp replay_trackers.cpp
  DEPS ldst_bus ldst_io ldst_messages ldst_flags)
# Where installed programs find their data (installed_data.hpp): share/ldst relative to bin/,
# from GNUInstallDirs (the layout of cmake/LdstInstall.cmake), so any install prefix works; a
# program run from its build tree reads this source tree's copies. Only installed_data.cpp
# carries these paths: the library's other objects stay free of them (ccache hits in any clone).
include(GNUInstallDirs)
file(RELATIVE_PATH ldst_data_from_bin "/prefix/${CMAKE_INSTALL_BINDIR}"
     "/prefix/${CMAKE_INSTALL_DATADIR}/ldst")
set_source_files_properties(installed_data.cpp PROPERTIES COMPILE_DEFINITIONS
  "LDST_DATA_FROM_BIN=\"${ldst_data_from_bin}\";LDST_SOURCE_TREE=\"${PROJECT_SOURCE_DIR}\"")
