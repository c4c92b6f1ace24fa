#!/usr/bin/env bash
# Regenerates docs/performance.md's measured table: every benchmark of the issue-22 table in one
# run (deploy/bench/perf_table.py: core_bench, bus_bench at 10 and 200 trackers, bus_bench
# secured vs plain, grpc_bench), each figure beside its peer from the same run. About 4 minutes
# on 2 cores. Run it on an otherwise idle machine: the figures are wall-clock rates and latencies.
#
#   deploy/bench/all.sh [BUILD_DIR]        (default build/, a RelWithDebInfo build with tests)
#   deploy/bench/all.sh --short [BUILD_DIR]  the CI version (about a minute), table to stdout only
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/../.."
if [[ "${1:-}" == "--short" ]]; then
  shift
  exec python3 deploy/bench/perf_table.py --short --build-dir "${1:-build}" \
    --check deploy/bench/baseline-short.json
fi
exec python3 deploy/bench/perf_table.py --build-dir "${1:-build}" --write docs/performance.md
