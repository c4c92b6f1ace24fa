ldst_add_library(ldst_estimation
  SOURCES sighting.cpp summary.cpp observability.cpp batch_estimator.cpp paper_estimator.cpp
          recursive_estimator.cpp estimator_choice.cpp
          network_estimator.cpp
  DEPS ldst_model)
