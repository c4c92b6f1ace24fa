# Association of untagged sightings (issue 24): the assignment solver, the associator, and
# seeded untagged sessions against their thresholds (well under 60 s).
ldst_add_test(association_test LABEL unit TIMEOUT 120
  SOURCES assignment_test.cpp association_test.cpp ${PROJECT_SOURCE_DIR}/tests/support/untagged_case.cpp
  DEPS ldst_estimation ldst_sim)
