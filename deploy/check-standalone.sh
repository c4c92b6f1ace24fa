#!/usr/bin/env bash
# CI stage `standalone`: the repository stands alone. A clone of HEAD into a fresh temporary
# folder with no sibling folders (no shared/ beside it, nothing else either) builds and passes the
# tests that read data files (tests/data/: the real NMEA logs), and no tracked file refers to a
# folder outside the repository.
#
# Usage: deploy/check-standalone.sh   (from any folder; tests the committed HEAD, not the work tree)
set -euo pipefail

# shellcheck source=deploy/env.sh
source "$(dirname "${BASH_SOURCE[0]}")/env.sh"
cd "${LDST_REPO_ROOT}"

# 1. Nothing tracked may point outside the repo: no sibling folder (a parent-relative shared/) and no variable
# naming one (the old LDST_ + SHARED_DIR, spelt in parts so this file does not match itself).
outside_var="LDST_""SHARED_DIR"
if git grep -n -I -e '\.\./shared' -e "${outside_var}"; then
  ldst_log "standalone: the tracked files above refer to a folder outside the repository"
  exit 1
fi

# 2. A clone alone in a new folder: build the data-reading tests there and run them.
parent="$(mktemp -d)"
trap 'rm -rf "${parent}"' EXIT
clone="${parent}/lds-tracker"
git clone --quiet --no-hardlinks "${LDST_REPO_ROOT}" "${clone}"
siblings="$(find "${parent}" -mindepth 1 -maxdepth 1 ! -name lds-tracker | wc -l)"
if ((siblings != 0)); then
  ldst_log "standalone: ${parent} is not empty beside the clone"
  exit 1
fi
ldst_log "standalone: clone of $(git rev-parse --short HEAD) alone in ${parent}"

# The clone's own scripts, with its own root: no variable of this checkout leaks in. The test
# binaries that read tests/data/ (a new one goes here), and the programs they run.
# (ingest_integration_test: the NMEA logs and the rangefinder streams; ldst_cot_unit_tests: the
# CoT event schema of tests/data/cot.)
tests=(nmea_test ingest_unit_test ingest_integration_test ldst_cot_unit_tests)
# tests/fuzz: each target's corpus replay (fuzz_replay_<target>) reads tests/fuzz/corpus/<target>/:
# every corpus folder of the clone, so a new target is covered without a change here.
for dir in "${clone}"/tests/fuzz/corpus/*/; do
  tests+=("$(basename "${dir}")_fuzz_replay")
done
env -u LDST_REPO_ROOT -u LDST_SOURCE_DIR -u CYCLONEDDS_URI \
  LDST_BUILD_TARGETS="${tests[*]} ldst-ingest ldst" \
  bash "${clone}/deploy/build.sh" build -DLDST_BENCHMARKS=OFF
(
  cd "${clone}"
  env -u LDST_REPO_ROOT -u LDST_SOURCE_DIR -u CYCLONEDDS_URI bash -c '
    set -euo pipefail
    source deploy/env.sh
    # Only the binaries above were built: every other test binary shows as <name>_NOT_BUILT.
    ctest --test-dir build --output-on-failure --no-tests=error -j2 --timeout 300 \
      -L "^(unit|integration)$" -E "_NOT_BUILT$"'
)
