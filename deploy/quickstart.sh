#!/usr/bin/env bash
# README command 1: install what is missing, build, run the main job.
#
# The main job is deploy/run-network.sh: the tracker network on loopback, a calibration through
# the gRPC API, errors before/after, and the paper's reproduction (summary.md and figures in
# out/network/reproduce/). Exits with the job's exit code.
set -euo pipefail

# shellcheck source=deploy/env.sh
source "$(dirname "${BASH_SOURCE[0]}")/env.sh"
cd "${LDST_REPO_ROOT}"

bash deploy/install-deps.sh
bash deploy/build.sh build

# The main job: the local tracker network on loopback with a simulated tracker (the paper's
# condition 12), a calibration run through the gRPC API, each target's position error before and
# after it, the paper reproduction (ldst reproduce) beside it; every process it starts is stopped.
out_dir="out/network"
rm -rf "${out_dir}"  # a fresh network: no stores or calibrations from an earlier run
ldst_log "quickstart: running deploy/run-network.sh --out ${out_dir}"
rc=0
# The gateway's web view on 127.0.0.1 (LDST_HTTP_LISTEN, default 127.0.0.1:8080); its URL is
# printed when the gateway is up. LDST_HOLD_S keeps the network up that long after the job.
bash deploy/run-network.sh --build-dir build --out "${out_dir}" \
  --http-listen "${LDST_HTTP_LISTEN:-127.0.0.1:8080}" --hold "${LDST_HOLD_S:-0}" || rc=$?
if ((rc != 0)); then
  ldst_log "quickstart: the main job FAILED (exit ${rc}); logs are under ${LDST_REPO_ROOT}/${out_dir}"
fi
exit "${rc}"
