#!/usr/bin/env bash
# The compose network's one-shot demo (service `demo`): through the gRPC API on the central host,
# calibrate each simulated tracker from the reference sightings its ingest publishes, and print,
# per tracker, the true installation/attitude errors of its scenario beside the calibration's
# estimate, and its latest positions before and after (the calibration column names what was
# applied). The estimate and the positions are printed as ldstctl's CSV (stable columns:
# services/ldstctl/output.hpp), which deploy/check-containers.sh parses. Exit 0 when both runs
# succeeded (set -e: a failed ldstctl ends it with its code).
#   usage: demo.sh GATEWAY_HOST:PORT
set -euo pipefail
server="${1:-127.0.0.1:50051}"
ctl() { ldstctl "$1" "$2" --server "${server}" "${@:3}"; }

ctl health check --wait 60s >/dev/null
echo "== trackers on the bus (central host)"
ctl trackers list
for tracker in tracker-a tracker-b; do
  scenario="/etc/ldst/compose/scenarios/${tracker}.json"
  echo
  echo "== ${tracker}: true errors of ${scenario} (rad)"
  grep -A5 '"errors"' "${scenario}" | sed -n '2,5p' | tr -d ' ,"'
  echo "== ${tracker}: positions before calibration (last 3)"
  ctl positions query --tracker "${tracker}" --start now-10s --end now+1m --page-size 3 --format csv
  echo "== ${tracker}: calibration run (paper model, 20 reference sightings)"
  ctl runs create --tracker "${tracker}" --model paper --collect 20 --collect-timeout 60s --wait \
    --deadline 120s
  echo "== ${tracker}: current calibration (estimate)"
  ctl calibrations get current --tracker "${tracker}" --format csv
  sleep 2
  echo "== ${tracker}: positions after calibration (last 3, calibration column set)"
  ctl positions query --tracker "${tracker}" --start now-2s --end now+1m --page-size 3 --format csv
done
