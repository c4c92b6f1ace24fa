# ldst-positioning: Observation + CalibrationParameters -> TargetPosition (see
# positioning_service.hpp). The logic is the ldst_positioning library; main.cpp only wires it.
ldst_add_library(ldst_positioning
  SOURCES position_engine.cpp positioning_config.cpp positioning_service.cpp
    restart_marks.cpp
  DEPS ldst_service ldst_messages ldst_bus ldst_model)
target_include_directories(ldst_positioning PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})

add_executable(ldst-positioning main.cpp)
target_link_libraries(ldst-positioning PRIVATE ldst_positioning ldst_flags)
ldst_target_warnings(ldst-positioning)
