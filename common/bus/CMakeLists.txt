# ldst_bus: typed RAII C++ layer over the Cyclone DDS C API (participant, topics, writers,
# readers, waitsets, shutdown signal), the QoS profiles, and the TopicTraits of idl/ldst.idl.
# Needs the ldst_idl target: the top-level CMakeLists.txt must add_subdirectory(idl) before
# common.
find_package(CycloneDDS 0.10 REQUIRED)
find_package(Threads REQUIRED)
ldst_add_library(ldst_bus
  SOURCES entity.cpp qos.cpp replay_window.cpp security_plugins.cpp shutdown.cpp status.cpp strings.cpp
          tracker_partition.cpp waitset.cpp
  DEPS ldst_base ldst_idl CycloneDDS::ddsc Threads::Threads fmt::fmt ${CMAKE_DL_LIBS})
