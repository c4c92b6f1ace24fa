cmake_minimum_required(VERSION 3.25)
project(lds_tracker VERSION 0.1.0 LANGUAGES C CXX)

# lds-tracker: INS/GPS/LDS target positioning and joint attitude/installation calibration.
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo)
endif()

option(LDST_WERROR "Treat warnings in the project's own code as errors" OFF)
option(LDST_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(LDST_UNIT_ONLY "Build only the core libraries and unit tests (sanitizer builds)" OFF)
option(LDST_BENCHMARKS "Build the Google Benchmark harnesses in tests/bench" ON)
option(LDST_TSAN "Build with ThreadSanitizer (deploy/test.sh build-tsan)" OFF)
option(LDST_FUZZ "Build the libFuzzer targets of tests/fuzz (clang; ASan + UBSan) and no test" OFF)
# The test suites (folders of tests/) to build; the sanitizer builds leave out e2e.
set(LDST_SUITES "unit;integration;e2e" CACHE STRING "tests/ suites to build")
# Folders of tests/ left out of those suites ("unit/core", "fuzz" for the corpus replays): the
# ThreadSanitizer build leaves out the single-threaded ones (deploy/test.sh).
set(LDST_SKIP_SUITES "" CACHE STRING "tests/ folders to leave out (unit/<name>, fuzz, ...)")

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
  set(CMAKE_C_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
endif()

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake /usr/share/cmake/geographiclib)
include(LdstWarnings)
include(LdstTestPaths)  # ldst_test_paths(): where a test finds binaries and source files
include(LdstLayers)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(GeographicLib REQUIRED)
find_package(GTest REQUIRED)
find_package(fmt REQUIRED)      # fmt::fmt: messages with numbers, locale-independent
find_package(CLI11 REQUIRED)    # CLI11::CLI11: the one command-line parser (header-only)

# The sanitizer builds: -O1 and line tables with function names (-g1; both win over
# RelWithDebInfo's -O2 -g): less compile time for the CI stages, and the sanitizers' stacks keep
# file:line. Empty (-DLDST_SANITIZER_OPT_FLAGS=) keeps RelWithDebInfo's flags.
set(LDST_SANITIZER_OPT_FLAGS "-O1;-g1" CACHE STRING "optimisation flags of the sanitizer builds")
if(LDST_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined
                      ${LDST_SANITIZER_OPT_FLAGS})
  add_link_options(-fsanitize=address,undefined)
endif()
if(LDST_TSAN)
  add_compile_options(-fsanitize=thread -fno-omit-frame-pointer ${LDST_SANITIZER_OPT_FLAGS})
  add_link_options(-fsanitize=thread)
endif()
if(LDST_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "LDST_FUZZ needs clang (CC=clang CXX=clang++), not ${CMAKE_CXX_COMPILER_ID}")
  endif()
  # Every library gets the fuzzer's coverage instrumentation; only tests/fuzz links libFuzzer.
  # -O1 and line tables only (they win over RelWithDebInfo's -O2 -g): libFuzzer's advice, and
  # a third less compile time for the CI stage; stack traces keep file:line.
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer
                      -fno-sanitize-recover=undefined -O1 -gline-tables-only)
  add_link_options(-fsanitize=address,undefined)
endif()

enable_testing()

add_subdirectory(idl)     # DDS data model -> ldst_idl; common/bus links it
add_subdirectory(common)  # science and runtime libraries (cmake/LdstLayers.cmake)
if(NOT LDST_UNIT_ONLY)
  add_subdirectory(proto)   # gRPC API -> ldst_proto
  add_subdirectory(services)
endif()
add_subdirectory(tests)
if(NOT LDST_UNIT_ONLY AND NOT LDST_FUZZ)
  include(LdstInstall)   # cmake --install layout: bin/, share/ldst/, lib/systemd/system/, /etc/ldst
  include(LdstPackage)   # cpack: the Debian package ldst_<version>_amd64.deb
endif()
ldst_check_layers()        # after every target exists: ctest `layers`
