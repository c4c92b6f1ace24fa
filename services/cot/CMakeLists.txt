# ldst-cot: TargetPosition + Observation -> Cursor-on-Target events over UDP and TCP (see
# cot_service.hpp). The event writer (cot_event) is a pure library of its own; main.cpp wires.
ldst_add_library(ldst_cot_event SOURCES cot_event.cpp DEPS ldst_bus ldst_plot fmt::fmt)
target_include_directories(ldst_cot_event PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})

ldst_add_library(ldst_cot
  SOURCES cot_config.cpp cot_outputs.cpp cot_service.cpp
  DEPS ldst_cot_event ldst_service ldst_messages ldst_bus ldst_io)

add_executable(ldst-cot main.cpp)
target_link_libraries(ldst-cot PRIVATE ldst_cot ldst_flags)
ldst_target_warnings(ldst-cot)
