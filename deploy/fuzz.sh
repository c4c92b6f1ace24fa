#!/usr/bin/env bash
# Usage: deploy/fuzz.sh [BUILD_DIR] [TARGET...]
#
# Builds the libFuzzer targets of tests/fuzz (clang, -DLDST_FUZZ=ON: ASan + UBSan + libFuzzer,
# only the targets and the libraries they need) in BUILD_DIR (default build-fuzz/) and runs
# each TARGET (default: all) for a bounded time, two at a time. Each run starts from the
# committed corpus tests/fuzz/corpus/<target>/ (read only) and writes what it finds to
# BUILD_DIR/fuzz-out/<target>/ (new inputs in corpus/, a crash, hang, leak or OOM input as
# crash-*, timeout-*, leak-*, oom-* in artifacts/, the log in fuzz.log).
# The script fails when any target crashes, hangs (one input longer than LDST_FUZZ_TIMEOUT_S),
# leaks, exceeds LDST_FUZZ_RSS_MB, or does not run at all. Keep a found input as a regression
# case: copy it to tests/fuzz/corpus/<target>/ (tests/fuzz/README.md).
#
#   LDST_FUZZ_SECONDS    time per target (default 15: 12 targets, two at a time, about 100 s)
#   LDST_FUZZ_TIMEOUT_S  one input may take at most this long (default 10)
#   LDST_FUZZ_RSS_MB     memory limit per target process (default 2048)
#   LDST_FUZZ_JOBS       targets run at the same time (default 2)
#   LDST_FUZZ_NO_BUILD=1 skip the build (BUILD_DIR already built)
set -euo pipefail

# shellcheck source=deploy/env.sh
source "$(dirname "${BASH_SOURCE[0]}")/env.sh"
cd "${LDST_REPO_ROOT}"

build_dir="build-fuzz"
if (($# > 0)); then
  build_dir="$1"
  shift
fi
[[ "${build_dir}" == /* ]] || build_dir="${LDST_REPO_ROOT}/${build_dir}"
seconds="${LDST_FUZZ_SECONDS:-15}"
timeout_s="${LDST_FUZZ_TIMEOUT_S:-10}"
rss_mb="${LDST_FUZZ_RSS_MB:-2048}"
jobs="${LDST_FUZZ_JOBS:-2}"
corpus_root="${LDST_REPO_ROOT}/tests/fuzz/corpus"

if [[ "${LDST_FUZZ_NO_BUILD:-0}" != 1 ]]; then
  CC="${LDST_FUZZ_CC:-clang}" CXX="${LDST_FUZZ_CXX:-clang++}" LDST_BUILD_TARGETS=ldst_fuzz_targets \
    bash deploy/build.sh "${build_dir}" -DLDST_FUZZ=ON -DLDST_BENCHMARKS=OFF
fi

targets=("$@")
if ((${#targets[@]} == 0)); then
  for dir in "${corpus_root}"/*/; do
    targets+=("$(basename "${dir}")")
  done
fi

# Leaks fail a run (libFuzzer's -detect_leaks is on by default; ASan must agree).
export ASAN_OPTIONS="detect_leaks=1:abort_on_error=0:symbolize=1:detect_stack_use_after_return=1"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
out_root="${build_dir}/fuzz-out"
mkdir -p "${out_root}"

# fuzz_one TARGET: one bounded run; its last line (stdout) is the target's summary.
fuzz_one() {
  local target="$1"
  local exe="${build_dir}/tests/fuzz/${target}_fuzz" out="${out_root}/${target}"
  rm -rf "${out}"
  mkdir -p "${out}/corpus" "${out}/artifacts"
  if [[ ! -x "${exe}" || ! -d "${corpus_root}/${target}" ]]; then
    printf '%-20s FAILED: no %s or no corpus/%s\n' "${target}" "${exe}" "${target}"
    return 1
  fi
  local rc=0
  # The first folder receives new inputs; the committed corpus is only read.
  (cd "${out}" && "${exe}" -max_total_time="${seconds}" -timeout="${timeout_s}" \
    -rss_limit_mb="${rss_mb}" -max_len=8192 -print_final_stats=1 \
    -artifact_prefix="${out}/artifacts/" "${out}/corpus" "${corpus_root}/${target}") \
    >"${out}/fuzz.log" 2>&1 || rc=$?
  local execs cov ft done_line
  execs="$(grep -m1 -o 'stat::number_of_executed_units: [0-9]*' "${out}/fuzz.log" | grep -o '[0-9]*$' || echo 0)"
  done_line="$(grep -E '^#[0-9]+.*(DONE|INITED)' "${out}/fuzz.log" | tail -n 1 || true)"
  cov="$(grep -o 'cov: [0-9]*' <<<"${done_line}" | grep -o '[0-9]*' || echo '?')"
  ft="$(grep -o 'ft: [0-9]*' <<<"${done_line}" | grep -o '[0-9]*' || echo '?')"
  if ((rc != 0)); then
    printf '%-20s FAILED (exit %d) execs=%s cov=%s; artifacts: %s\n' "${target}" "${rc}" \
      "${execs}" "${cov}" "$(ls "${out}/artifacts" | tr '\n' ' ')"
    grep -E 'ERROR: (AddressSanitizer|LeakSanitizer|libFuzzer)|runtime error|SUMMARY|fuzz property' \
      "${out}/fuzz.log" | head -n 5 | sed 's/^/    /'
    return 1
  fi
  printf '%-20s ok  %ds execs=%s (%s/s) cov=%s ft=%s corpus=%s new_inputs=%s\n' "${target}" \
    "${seconds}" "${execs}" "$((execs / (seconds > 0 ? seconds : 1)))" "${cov}" "${ft}" \
    "$(find "${corpus_root}/${target}" -type f | wc -l)" "$(find "${out}/corpus" -type f | wc -l)"
}
export -f fuzz_one
export build_dir out_root corpus_root seconds timeout_s rss_mb

ldst_log "fuzz: ${#targets[@]} targets x ${seconds} s, ${jobs} at a time (output: ${out_root})"
start=${SECONDS}
rc=0
printf '%s\n' "${targets[@]}" | xargs -P "${jobs}" -I{} bash -c 'fuzz_one "$@"' _ {} \
  >"${out_root}/summary.txt" || rc=$?
sort "${out_root}/summary.txt" | sed 's/^/  /' >&2
ldst_log "fuzz: done in $((SECONDS - start)) s"
if ((rc != 0)); then
  ldst_log "fuzz: FAILED (logs: ${out_root}/<target>/fuzz.log)"
  exit 1
fi
