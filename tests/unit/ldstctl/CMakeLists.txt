# ldstctl's library (services/ldstctl), linked directly: parsing, formats, exit codes, the help
# of every command and the UNAVAILABLE path. Against a real gateway: tests/integration/gateway
# (gateway_gap_test runs `ldstctl gaps list`) and tests/e2e/network.
if(TARGET ldstctl_lib)
  ldst_add_test(ldstctl_test LABEL unit SOURCES ldstctl_test.cpp DEPS ldstctl_lib TIMEOUT 60)
endif()
