# The ldst binary run for real: simulate -> calibrate -> position, reproduce, errors, --help.
ldst_add_test(ldst_cli_test LABEL integration SOURCES ldst_cli_test.cpp DEPS ldst_io ldst_sim TIMEOUT 600)
ldst_test_paths(ldst_cli_test kLdst "$<TARGET_FILE:ldst>")
add_dependencies(ldst_cli_test ldst)

# ldst network-reproduce reduced, in process: checks pass (NEES over 1000 runs), SVGs
# well-formed, planted covariance (2x, +-10 %) and calibration (3x) errors fail the checks, the
# NEES fix. 18 s in all at load 8 (the planted-covariance case 11 s); the timeout leaves room for
# the sanitizer builds.
ldst_add_test(network_reproduce_test LABEL integration
              SOURCES network_reproduce_test.cpp ${PROJECT_SOURCE_DIR}/tests/support/xml_check.cpp
              DEPS ldst_cli TIMEOUT 600)
