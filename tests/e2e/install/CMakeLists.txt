# Installed data paths and ldst-probe's host.env, from real binaries (install_test.py says what
# it checks): the build tree's ldst-gateway and ldst-probe copied into a prefix laid out as
# cmake/LdstInstall.cmake does, and run from there.
if(DEFINED ENV{LDST_PYTHON} AND NOT LDST_PYTHON)
  set(LDST_PYTHON $ENV{LDST_PYTHON} CACHE FILEPATH "Python with grpcio and grpc_tools")
endif()
set(LDST_PYTHON /usr/bin/python3 CACHE FILEPATH "Python with grpcio and grpc_tools")
ldst_add_script_test(install_paths_and_host_env
  TARGETS ldst-gateway ldst-probe
  COMMAND ${LDST_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/install_test.py
          --gateway $<TARGET_FILE:ldst-gateway> --probe $<TARGET_FILE:ldst-probe>
          --source-dir ${PROJECT_SOURCE_DIR})
set_tests_properties(install_paths_and_host_env PROPERTIES LABELS e2e TIMEOUT 120)
