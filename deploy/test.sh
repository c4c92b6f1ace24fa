#!/usr/bin/env bash
# README command 2: install what is missing, build, run every test.
#
#   1. deploy/install-deps.sh, then deploy/check-format.sh (.clang-format is followed)
#   2. build/      : RelWithDebInfo, -Werror        -> ctest: unit, integration, e2e
#                    (e2e_multihost: three hosts in network namespaces, as root), then
#      package     : deploy/check-package.sh: build/'s .deb (cpack) installed with apt
#                    into a fresh debian:12 container (podman, deploy/containers/engine.sh) and
#                    run there from installed paths with --network none: the quick network, the
#                    page, a calibration through ldstctl, ldst-probe, the units verified, a purge
#      containers  : deploy/check-containers.sh: the image built with podman exactly as a user
#                    does, the compose network up (healthchecks, demo errors before/after, a
#                    killed positioning back, down/up keeps the stores)
#      bench       : deploy/bench/all.sh --short: the performance table's benchmarks in a bounded
#                    run (about a minute); fails when a ratio to its same-run peer is more than
#                    2x worse than deploy/bench/baseline-short.json's (docs/performance.md)
#   3. standalone  : a clone of HEAD alone in a fresh temp folder builds and passes the tests
#                    that read data files (deploy/check-standalone.sh)
#   4. build-asan/ : ASan + UBSan (gcc, -O1 -g1), the suites of LDST_SANITIZED_SUITES (default
#                    "unit;integration": the integration tests spawn the sanitized service
#                    binaries of build-asan/), no e2e, no benchmarks; deploy/lsan.supp
#   5. build-tsan/ : ThreadSanitizer (gcc, -O1 -g1), the same suites but the single-threaded
#                    unit suites and fuzz replays (tsan_skip below), with deploy/tsan.supp.
#                    A sanitizer report from any process, a spawned service's too, fails the
#                    stage (BUILD_DIR/sanitizer-reports/). LDST_ASAN_STAGE=0 / LDST_TSAN_STAGE=0
#                    skip a stage (local use)
#   6. fuzz        : deploy/fuzz.sh: the libFuzzer targets of tests/fuzz built with clang
#                    (build-fuzz/, ASan + UBSan) and each run for LDST_FUZZ_SECONDS (15 s) from
#                    tests/fuzz/corpus; a crash, hang, leak or OOM fails the stage
#                    (LDST_FUZZ_STAGE=0 skips it)
#
# Every stage runs even when an earlier test stage failed (a failed build skips
# only its own tests); the script exits non-zero if any stage failed.
# A ctest run that finds no test at all counts as a failure. A test that fails is run once
# more: failing twice fails its stage; passing the second time is reported as FLAKY in the
# summary (a sanitizer report from either run still fails the stage). The summary, the end of
# the log, names every test that failed.
set -euo pipefail

# shellcheck source=deploy/env.sh
source "$(dirname "${BASH_SOURCE[0]}")/env.sh"
cd "${LDST_REPO_ROOT}"

ldst_log "test: CYCLONEDDS_URI=${CYCLONEDDS_URI}"
config="${CYCLONEDDS_URI#file://}"
if [[ ! -f "${config}" ]]; then
  ldst_log "test: Cyclone DDS config ${config} not found; refusing to run DDS tests without it"
  exit 1
fi

# Sanitizers: fail on the first UB report, with stacks; leaks fail the test too.
export ASAN_OPTIONS="${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=0:halt_on_error=1:strict_init_order=1:detect_stack_use_after_return=1}"
export UBSAN_OPTIONS="${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}"

failed=()
timings=()
test_notes=()

# run_ctest BUILD_DIR ARGS...: ctest over BUILD_DIR with ARGS. The tests that fail are run once
# more (ctest --rerun-failed, same ARGS). A test that passes then is FLAKY: the stage passes and
# the summary names it (BUILD_DIR/Testing/Temporary/flaky.txt), so it gets fixed, not forgotten.
# A test that fails twice fails the stage (BUILD_DIR/Testing/Temporary/failed.txt).
run_ctest() {
  local dir="$1"
  shift
  local tmp="${dir}/Testing/Temporary"
  rm -f "${tmp}/LastTestsFailed.log" "${tmp}/flaky.txt" "${tmp}/failed.txt"
  local rc=0
  ctest --test-dir "${dir}" "$@" || rc=$?
  ((rc != 0)) || return 0
  # No test failed: ctest itself did (no test found, a bad argument).
  [[ -s "${tmp}/LastTestsFailed.log" ]] || return "${rc}"
  local first
  first="$(cut -d: -f2- "${tmp}/LastTestsFailed.log")"
  ldst_log "test: rerunning once what failed in ${dir}: $(paste -sd' ' <<<"${first}")"
  rc=0
  # --rerun-failed runs exactly the tests of LastTestsFailed.log (and ignores -L); on a failure
  # ctest writes that file anew.
  ctest --test-dir "${dir}" "$@" --rerun-failed || rc=$?
  local again="" name
  if ((rc != 0)); then
    [[ -s "${tmp}/LastTestsFailed.log" ]] || return "${rc}"
    again="$(cut -d: -f2- "${tmp}/LastTestsFailed.log")"
  fi
  while IFS= read -r name; do
    if grep -qxF -- "${name}" <<<"${again}"; then
      echo "${name}" >>"${tmp}/failed.txt"
    else
      echo "${name}" >>"${tmp}/flaky.txt"
    fi
  done <<<"${first}"
  return "${rc}"
}

# note_tests BUILD_DIR: what run_ctest wrote of BUILD_DIR's tests, for the summary (the end of
# the log, which is what CI shows first).
note_tests() {
  local tmp="$1/Testing/Temporary" name
  if [[ -s "${tmp}/failed.txt" ]]; then
    while IFS= read -r name; do test_notes+=("FAILED twice  $1: ${name}"); done <"${tmp}/failed.txt"
  fi
  if [[ -s "${tmp}/flaky.txt" ]]; then
    while IFS= read -r name; do test_notes+=("FLAKY (failed, then passed)  $1: ${name}"); done <"${tmp}/flaky.txt"
  fi
}

# stage NAME CMD...: run one stage, remember whether it failed and how long it took.
stage() {
  local name="$1"
  shift
  local start=${SECONDS} rc=0
  ldst_log "test: ===== ${name} ====="
  "$@" || rc=$?
  timings+=("$(printf '%-14s %5d s  %s' "${name}" "$((SECONDS - start))" "$([[ ${rc} == 0 ]] && echo ok || echo "FAILED (exit ${rc})")")")
  if ((rc != 0)); then
    failed+=("${name}")
    return 1
  fi
}

summary() {
  ldst_log "test: ===== summary ====="
  printf '  %s\n' "${timings[@]}" >&2
  if ((${#test_notes[@]} > 0)); then
    ldst_log "test: tests that failed (their output is above, under the stage's name):"
    printf '  %s\n' "${test_notes[@]}" >&2
  fi
  if ((${#failed[@]} > 0)); then
    ldst_log "test: FAILED: ${failed[*]}"
    exit 1
  fi
  ldst_log "test: all stages passed"
}

stage install-deps bash deploy/install-deps.sh || summary
stage format bash deploy/check-format.sh || true

if stage build bash deploy/build.sh build; then
  stage ctest run_ctest build --output-on-failure --no-tests=error -j2 --timeout 600 || true
  note_tests build
  stage bench bash deploy/bench/all.sh --short build || true
  stage package bash deploy/check-package.sh build || true
fi
stage containers bash deploy/check-containers.sh || true

stage standalone bash deploy/check-standalone.sh || true

# The sanitizer builds: everything the unit and integration tests need, no e2e, no benchmarks.
sanitized_suites="${LDST_SANITIZED_SUITES:-unit;integration}"
sanitized_build=(-DLDST_BENCHMARKS=OFF "-DLDST_SUITES=${sanitized_suites}")
# Unit tests alone need only the libraries: no services, no proto.
if [[ "${sanitized_suites}" == unit ]]; then
  sanitized_build+=(-DLDST_UNIT_ONLY=ON)
else
  sanitized_build+=(-DLDST_UNIT_ONLY=OFF)
fi
sanitized_tests=(-L "^(${sanitized_suites//;/|})\$" --output-on-failure --no-tests=error -j2 --timeout 600)

# sanitized_ctest BUILD_DIR OPTION_VAR...: the sanitized suites of BUILD_DIR, in a subshell. Every
# process's report goes to BUILD_DIR/sanitizer-reports/report.<pid> (log_path appended to each
# OPTION_VAR): the test's own and those of the services it spawns, whose stderr is a log in a
# temp folder the test deletes. Any report fails the stage, even one from a child whose exit
# status its test does not check; the reports are printed.
sanitized_ctest() (
  dir="$1"
  shift
  reports="${dir}/sanitizer-reports"
  rm -rf "${reports}"
  mkdir -p "${reports}"
  for var in "$@"; do
    export "${var}=${!var:-}:log_path=${reports}/report"
  done
  rc=0
  run_ctest "${dir}" "${sanitized_tests[@]}" || rc=$?
  if compgen -G "${reports}/report.*" >/dev/null; then
    ldst_log "test: sanitizer reports in ${reports}:"
    for file in "${reports}"/report.*; do
      printf '\n==> %s <==\n' "${file}" >&2
      cat "${file}" >&2
    done
    ((rc != 0)) || rc=1
  fi
  exit "${rc}"
)

# LDST_ASAN_STAGE=0 and LDST_TSAN_STAGE=0 skip a sanitizer stage (local use).
export LSAN_OPTIONS="${LSAN_OPTIONS:-suppressions=${LDST_REPO_ROOT}/deploy/lsan.supp:print_suppressions=0}"
if [[ "${LDST_ASAN_STAGE:-1}" == 1 ]] &&
  stage build-asan bash deploy/build.sh build-asan -DLDST_SANITIZE=ON "${sanitized_build[@]}"; then
  stage ctest-asan sanitized_ctest build-asan ASAN_OPTIONS UBSAN_OPTIONS LSAN_OPTIONS || true
  note_tests build-asan
fi

export TSAN_OPTIONS="${TSAN_OPTIONS:-halt_on_error=1:second_deadlock_stack=1:suppressions=${LDST_REPO_ROOT}/deploy/tsan.supp}"
# TSan has nothing to check in a test of one thread: the unit suites but the bus's (DDS threads)
# and the fuzz corpus replays are left out of this build. Every integration test stays: it runs
# the multi-threaded services, built with TSan.
tsan_skip="fuzz;unit/cli;unit/core;unit/estimation;unit/ingest;unit/io;unit/messages;unit/nmea;unit/plot;unit/service"
if [[ "${LDST_TSAN_STAGE:-1}" == 1 ]] &&
  stage build-tsan bash deploy/build.sh build-tsan -DLDST_TSAN=ON "${sanitized_build[@]}" \
    "-DLDST_SKIP_SUITES=${tsan_skip}"; then
  stage ctest-tsan sanitized_ctest build-tsan TSAN_OPTIONS || true
  note_tests build-tsan
fi

if [[ "${LDST_FUZZ_STAGE:-1}" == 1 ]]; then
  stage fuzz bash deploy/fuzz.sh build-fuzz || true
fi

summary
