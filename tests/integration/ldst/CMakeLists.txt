# The ldst binary run for real: simulate -> calibrate -> position, reproduce, errors, --help.
ldst_add_test(ldst_cli_test LABEL integration SOURCES ldst_cli_test.cpp DEPS ldst_io ldst_sim TIMEOUT 600)
ldst_test_paths(ldst_cli_test kLdst "$<TARGET_FILE:ldst>")
add_dependencies(ldst_cli_test ldst)

# ldst network-reproduce reduced, in process: checks pass, SVGs well-formed, the NEES fix.
ldst_add_test(network_reproduce_test LABEL integration
              SOURCES network_reproduce_test.cpp ${PROJECT_SOURCE_DIR}/tests/support/xml_check.cpp
              DEPS ldst_cli TIMEOUT 120)
