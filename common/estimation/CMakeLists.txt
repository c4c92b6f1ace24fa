ldst_add_library(ldst_estimation
  SOURCES sighting.cpp summary.cpp observability.cpp batch_estimator.cpp paper_estimator.cpp
          recursive_estimator.cpp estimator_choice.cpp
          network_estimator.cpp network_layout.cpp network_gauge.cpp network_solution.cpp
          network_report.cpp network_linearity.cpp chi_square.cpp calibration_health.cpp
          assignment.cpp association.cpp untagged_network.cpp nees_bootstrap.cpp
  DEPS ldst_model)
