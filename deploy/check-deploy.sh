#!/usr/bin/env bash
# deploy/check-deploy.sh [BUILD_DIR]: what of the deployment CI checks by reading it:
# deploy/compose/docker-compose.yml accepted by `docker-compose config`, with every service.
# The Debian package is built, installed and run in a fresh container by deploy/check-package.sh
# (CI stage `package`), not on this machine: installing it here would change the CI host
# (a user, /etc/ldst, units). BUILD_DIR (default build) holds the logs.
# Exit 0 when every check passed, 1 otherwise.
set -euo pipefail

# shellcheck source=deploy/env.sh
source "$(dirname "${BASH_SOURCE[0]}")/env.sh"
cd "${LDST_REPO_ROOT}"

build_dir="${1:-build}"
[[ "${build_dir}" == /* ]] || build_dir="${LDST_REPO_ROOT}/${build_dir}"
mkdir -p "${build_dir}"

fail() {
  ldst_log "check-deploy: FAILED: $*"
  exit 1
}

# ---- the compose file --------------------------------------------------------------------
compose_log="${build_dir}/compose-config.yml"
docker-compose --project-directory deploy/compose -f deploy/compose/docker-compose.yml config \
  >"${compose_log}" 2>"${compose_log}.err" || {
  cat "${compose_log}.err" >&2
  fail "docker-compose config"
}
[[ -s "${compose_log}.err" ]] && { cat "${compose_log}.err" >&2; fail "docker-compose config warned"; }
services="$(docker-compose --project-directory deploy/compose -f deploy/compose/docker-compose.yml config --services | sort | tr '\n' ' ')"
for s in central central-calibration tracker-a tracker-a-positioning tracker-b tracker-b-positioning demo; do
  [[ " ${services}" == *" ${s} "* ]] || fail "the compose file lacks the service ${s} (has: ${services})"
done
ldst_log "check-deploy: docker-compose config accepted the compose file; services: ${services}"
ldst_log "check-deploy: all checks passed"
