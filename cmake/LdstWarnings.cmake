# ldst_target_warnings(<target>): the project's warning set, -Werror when LDST_WERROR is on.
function(ldst_target_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wshadow -Wconversion
                                           -Wno-sign-conversion)
  if(LDST_WERROR)
    target_compile_options(${target} PRIVATE -Werror)
  endif()
endfunction()

# ldst_add_library(<name> SOURCES ... DEPS ...): a static library rooted at common/ for includes.
function(ldst_add_library name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  add_library(${name} STATIC ${ARG_SOURCES})
  target_include_directories(${name} PUBLIC ${PROJECT_SOURCE_DIR}/common)
  target_link_libraries(${name} PUBLIC ${ARG_DEPS})
  ldst_target_warnings(${name})
endfunction()

# ldst_add_test(<name> LABEL <label> SOURCES ... DEPS ...): a GoogleTest binary registered with ctest.
function(ldst_add_test name)
  cmake_parse_arguments(ARG "" "LABEL;TIMEOUT" "SOURCES;DEPS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_DEPS} GTest::gtest GTest::gtest_main)
  # tests/support: the one home of the fixtures every suite shares (temp dirs, child processes,
  # the test domain, the bus environment, the service and gateway harnesses).
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
  ldst_target_warnings(${name})
  if(NOT ARG_TIMEOUT)
    set(ARG_TIMEOUT 300)
  endif()
  # Tests find their data files (tests/data/) through LDST_SOURCE_DIR: everything a test reads
  # lives inside the repository (deploy/check-standalone.sh proves it in a lone clone).
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60
                       PROPERTIES LABELS ${ARG_LABEL} TIMEOUT ${ARG_TIMEOUT}
                                  ENVIRONMENT "LDST_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
endfunction()

# ldst_add_script_test(<name> TARGETS <target>... COMMAND <command>...): a test that runs COMMAND
# when every target exists; otherwise a failing test naming the missing targets (never a silent
# gap). The end-to-end scripts (tests/e2e/*) use it.
function(ldst_add_script_test name)
  cmake_parse_arguments(ARG "" "" "TARGETS;COMMAND" ${ARGN})
  set(missing "")
  foreach(target ${ARG_TARGETS})
    if(NOT TARGET ${target})
      list(APPEND missing ${target})
    endif()
  endforeach()
  if(missing)
    add_test(NAME ${name}
             COMMAND sh -c "echo 'FAIL: ${name} needs the targets: ${missing}' >&2; exit 1")
  else()
    add_test(NAME ${name} COMMAND ${ARG_COMMAND})
  endif()
endfunction()
