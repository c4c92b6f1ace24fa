ldst_add_test(core_test LABEL unit
  SOURCES geodesy_test.cpp rotation_test.cpp positioning_test.cpp estimation_test.cpp sim_test.cpp
          param_set_test.cpp estimator_choice_test.cpp status_macros_test.cpp
          single_tracker_fixes_test.cpp
  DEPS ldst_estimation ldst_sim)

ldst_add_test(network_estimator_test LABEL unit
  SOURCES network_estimator_test.cpp
  DEPS ldst_estimation ldst_sim)

ldst_add_test(calibration_health_test LABEL unit
  SOURCES calibration_health_test.cpp
  DEPS ldst_estimation ldst_sim)
target_include_directories(calibration_health_test PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
