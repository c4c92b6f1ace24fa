#!/usr/bin/env bash
# deploy/check-containers.sh: the image and the compose network, run for real with podman (CI
# stage `containers` of deploy/test.sh; a user can run it too, as root):
#
#   1. deploy/containers/engine.sh: podman, its Docker API, the Debian 12 base image;
#   2. the image built as a user builds it: `podman build -f deploy/docker/Dockerfile -t
#      ldst:latest .` (the compile goes through the Dockerfile's ccache cache mount, which the
#      engine keeps between runs: a rebuild after a source change takes minutes);
#   3. deploy/compose/docker-compose.yml up with docker-compose 1.29 against podman, as project
#      ldstci<pid>, on a bridge this test makes: `internal` (no route out), on a /24 that is in
#      no route, on no interface and in no podman network; the gateway's port published on a
#      free 127.0.0.1 port (LDST_GRPC_PUBLISH=127.0.0.1:). podman runs healthchecks from systemd
#      timers, which do not run here, so this script runs `podman healthcheck run` for every
#      container every 3 s itself (else `condition: service_healthy` waits for ever);
#   4. every healthcheck healthy (bounded), then what `demo` prints: both trackers calibrated
#      through the API (one current `paper` calibration each, positions before without a
#      calibration and after carrying it); and, as README command 1 computes them, the 3D errors
#      of every position the gateway stored against the truth of its observation (`ldst
#      simulate` with the tracker's scenario and seed, run in the image): before >= 4 m per km
#      of range (the scenario's errors show), after <= 2.5 m per km and <= a third of before;
#   5. tracker-a's ldst-positioning killed with SIGKILL (a crash): its container comes back
#      (restart: on-failure) into tracker-a's namespace and new positions of tracker-a are stored;
#   6. `down` (volumes kept) and `up` again without the demo: the gateway's store still has the
#      positions from before and both trackers' current calibrations are the demo's.
# Figures: image build time, time to all healthy, demo errors before/after, restart to new
# positions, time to healthy after the second up. Everything this test made (containers,
# network, volumes) is removed at the end, also on failure; the image and the compile cache are
# kept, and on failure its logs (a temp folder it names). Exit 0 when every check passed, 1
# otherwise.
#   usage: deploy/check-containers.sh            (as root)
set -euo pipefail

# shellcheck source=deploy/env.sh
source "$(dirname "${BASH_SOURCE[0]}")/env.sh"
cd "${LDST_REPO_ROOT}"

fail() {
  ldst_log "check-containers: FAILED: $*"
  exit 1
}
log() { ldst_log "check-containers: $*"; }
((EUID == 0)) || fail "run as root (podman's rootful engine)"
stage_start=${SECONDS}

bash deploy/containers/engine.sh || fail "deploy/containers/engine.sh"
export DOCKER_HOST=unix:///run/podman/podman.sock

work="$(mktemp -d -t ldst-containers.XXXXXX)"
project="ldstci$$"
compose=(docker-compose --project-directory deploy/compose -f deploy/compose/docker-compose.yml
  -p "${project}")
pump_pid=""

# down ARGS...: docker-compose down, again when podman still counts a container as using the
# network (it removes a host's holder and the network only after the containers in its namespace).
down() {
  local _
  for _ in 1 2 3; do
    "${compose[@]}" down -t 10 "$@" >>"${work}/down.log" 2>&1 && return 0
    sleep 1
  done
  return 1
}

cleanup() {
  local rc=$?
  set +e
  if [[ -n "${pump_pid}" ]]; then
    kill "${pump_pid}" 2>/dev/null
    wait "${pump_pid}" 2>/dev/null
  fi
  if ((rc != 0)); then
    log "container states and log ends at the failure (project ${project}):"
    podman ps -a --filter "label=com.docker.compose.project=${project}" \
      --format '  {{.Names}} {{.Status}}' >&2 || true
    for c in $(podman ps -a -q --filter "label=com.docker.compose.project=${project}"); do
      echo "---- $(podman inspect -f '{{.Name}}' "${c}")" >&2
      podman logs --tail 15 "${c}" >&2 2>&1 || true
    done
  fi
  # Whatever down leaves goes by the project's label.
  down -v --remove-orphans || true
  podman rm -f $(podman ps -a -q --filter "label=com.docker.compose.project=${project}") \
    >/dev/null 2>&1 || true
  podman network rm -f "${project}_ldst" >/dev/null 2>&1 || true
  podman volume rm -f $(podman volume ls -q --filter "label=com.docker.compose.project=${project}") \
    >/dev/null 2>&1 || true
  if [[ -n "$(podman ps -a -q --filter "label=com.docker.compose.project=${project}")" ]] ||
    podman network exists "${project}_ldst" ||
    [[ -n "$(podman volume ls -q --filter "label=com.docker.compose.project=${project}")" ]]; then
    ldst_log "check-containers: FAILED: project ${project} not fully removed (log ${work}/down.log)"
    rc=1
  fi
  if ((rc == 0)); then
    rm -rf "${work}"
  else
    ldst_log "check-containers: logs kept in ${work}"
  fi
  exit "${rc}"
}
trap cleanup EXIT
trap 'exit 130' INT TERM

# ---- 2. the image ---------------------------------------------------------------------------
log "podman build -f deploy/docker/Dockerfile -t ldst:latest . (log ${work}/build.log)"
t0=${SECONDS}
podman build -f deploy/docker/Dockerfile -t ldst:latest . >"${work}/build.log" 2>&1 || {
  tail -n 40 "${work}/build.log" >&2
  fail "podman build (log ${work}/build.log)"
}
build_s=$((SECONDS - t0))
# The per-source layers (~3 GB a run in the build stage) left untagged by this build or earlier
# ones; the build stage's packages' layer is kept.
podman image prune -f --filter label=org.lds-tracker.per-source=true >/dev/null ||
  fail "podman image prune of the build stage's layers"
ccache_line="$(grep -m1 -E '^ *Hits:' "${work}/build.log" | tr -s ' ' | sed 's/^ //' || true)"
log "image ldst:latest built in ${build_s} s ($(podman image inspect -f '{{.Size}}' ldst:latest | numfmt --to=iec); ccache ${ccache_line:-not run: layers cached})"

# ---- 3. a network nobody uses, and up -------------------------------------------------------
# A /24 under 10.231.0.0/16 that overlaps no route (any table), no interface address and no
# podman network.
taken="$( {
  ip -4 route show table all | awk '$1 != "default" && $1 != "broadcast" && $1 != "local" { print $1 } $1 == "broadcast" || $1 == "local" { print $2 }'
  ip -4 -o addr show | awk '{ print $4 }'
  for n in $(podman network ls --format '{{.Name}}'); do
    podman network inspect "${n}" --format '{{range .Subnets}}{{.Subnet}} {{end}}' | tr ' ' '\n'
  done
} | grep -E '^[0-9.]+(/[0-9]+)?$' || true)"
net="$("${LDST_PYTHON}" - "${taken}" <<'PY'
import ipaddress, sys
taken = [ipaddress.ip_network(t, strict=False) for t in sys.argv[1].split()]
for third in range(50, 250):
    candidate = ipaddress.ip_network(f"10.231.{third}.0/24")
    if not any(candidate.overlaps(t) for t in taken):
        print(f"10.231.{third}")
        break
PY
)"
[[ -n "${net}" ]] || fail "no free /24 in 10.231.50-249.0/24 (routes, addresses, podman networks)"
export LDST_NET="${net}" LDST_NET_INTERNAL=true LDST_GRPC_PUBLISH=127.0.0.1:
log "project ${project}: network ${net}.0/24, internal, gateway port on a free 127.0.0.1 port"

name_of() { echo "${project}_$1_1"; }
healthchecked=(central-gateway central-calibration tracker-a-ingest tracker-a-positioning
  tracker-b-ingest tracker-b-positioning)
# podman's healthchecks, run by this script (no systemd timers here): every container that has
# one, in parallel, every 3 s (an absent container's run just fails).
pump_healthchecks() {
  local s
  while true; do
    for s in "${healthchecked[@]}"; do
      podman healthcheck run "$(name_of "${s}")" >/dev/null 2>&1 &
    done
    wait
    sleep 3
  done
}
pump_healthchecks &
pump_pid=$!

# wait_healthy LIMIT_S: every healthchecked container healthy within LIMIT_S; prints the seconds.
wait_healthy() {
  local limit="$1" start=${SECONDS} s all
  while ((SECONDS - start < limit)); do
    all=1
    for s in "${healthchecked[@]}"; do
      [[ "$(podman inspect -f '{{.State.Health.Status}}' "$(name_of "${s}")" 2>/dev/null)" == healthy ]] || {
        all=0
        break
      }
    done
    ((all)) && {
      echo $((SECONDS - start))
      return 0
    }
    sleep 1
  done
  return 1
}
# up ARGS...: docker-compose up -d in the background (it waits for service_healthy itself), and
# the seconds until every healthcheck is healthy.
up() {
  "${compose[@]}" up -d "$@" >"${work}/up.log" 2>&1 &
  local up_pid=$! healthy_s
  healthy_s="$(wait_healthy 300)" || {
    kill "${up_pid}" 2>/dev/null
    cat "${work}/up.log" >&2
    fail "not every container healthy within 300 s"
  }
  wait "${up_pid}" || {
    cat "${work}/up.log" >&2
    fail "docker-compose up -d $*"
  }
  echo "${healthy_s}"
}

healthy_s="$(up)"
log "all ${#healthchecked[@]} healthchecks healthy ${healthy_s} s after up"
published="$(podman port "$(name_of central)" 50051/tcp || true)"
[[ "${published}" == 127.0.0.1:* ]] || fail "the gateway's port is published as '${published}', not on 127.0.0.1"
ip_of() { podman inspect -f "{{(index .NetworkSettings.Networks \"${project}_ldst\").IPAddress}}" "$(name_of "$1")"; }
for h in central:10 tracker-a:11 tracker-b:12; do
  [[ "$(ip_of "${h%%:*}")" == "${net}.${h##*:}" ]] || fail "${h%%:*} is at $(ip_of "${h%%:*}"), not ${net}.${h##*:}"
done
[[ "$(podman network inspect "${project}_ldst" --format '{{.Internal}}')" == true ]] ||
  fail "network ${project}_ldst is not internal"

# ---- 4. the demo ----------------------------------------------------------------------------
demo="$(name_of demo)"
demo_rc="$(timeout 400 podman wait "${demo}")" || fail "demo did not end within 400 s"
podman logs "${demo}" >"${work}/demo.log" 2>&1
[[ "${demo_rc}" == 0 ]] || {
  cat "${work}/demo.log" >&2
  fail "demo exited ${demo_rc}"
}
# The truth of each simulated tracker (ldst simulate with its scenario and seed, in a container
# of the image without a network) and every position the gateway stored for it, compared as
# README command 1 does (deploy/run-network.sh): position k belongs to the truth row of its
# observation_sequence.
for t in tracker-a tracker-b; do
  seed="$("${LDST_PYTHON}" -c 'import json, sys; print(json.load(open(sys.argv[1]))["trackers"][0]["sim"]["seed"])' \
    "deploy/compose/config/ingest-${t}.json")"
  mkdir -m 0777 "${work}/truth-${t}"
  podman run --rm --network none -v "${LDST_REPO_ROOT}/deploy/compose/scenarios:/etc/ldst/compose/scenarios:ro" \
    -v "${work}/truth-${t}:/out" ldst:latest ldst simulate --scenario "/etc/ldst/compose/scenarios/${t}.json" \
    --seed "${seed}" --out /out >"${work}/truth-${t}.log" 2>&1 || {
    cat "${work}/truth-${t}.log" >&2
    fail "ldst simulate ${t} in the image"
  }
  podman exec "$(name_of central-gateway)" ldstctl positions query --tracker "${t}" --start now-1h \
    --end now+1m --all --format csv --server 127.0.0.1:50051 >"${work}/positions-${t}.csv" ||
    fail "ldstctl positions query --tracker ${t}"
done
"${LDST_PYTHON}" - "${work}" <<'PY' >"${work}/demo-check.txt" 2>&1 || {
import csv, io, math, re, statistics, sys

work = sys.argv[1]
sections, title = {}, None
for line in open(f"{work}/demo.log"):
    line = line.rstrip("\n")
    m = re.match(r"^== (\S+): (\S+ \S+)", line)
    if m:
        title = (m.group(1), m.group(2))
        sections[title] = []
    elif title and line:
        sections[title].append(line)


def demo_rows(tracker, key):
    lines = sections.get((tracker, key))
    if not lines:
        sys.exit(f"{tracker}: the demo printed no '{key}' section")
    return [r for r in csv.DictReader(io.StringIO("\n".join(lines))) if r.get("stamp_ns") or r.get("model")]


for tracker in ("tracker-a", "tracker-b"):
    current = demo_rows(tracker, "current calibration")
    if len(current) != 1 or current[0]["model"] != "paper" or not current[0]["estimated"]:
        sys.exit(f"{tracker}: the demo's current calibration: {current} (want one paper calibration)")
    cal = current[0]["name"]
    before = demo_rows(tracker, "positions before")
    after = demo_rows(tracker, "positions after")
    if not before or any(r["calibration"] for r in before):
        sys.exit(f"{tracker}: positions before: {len(before)} rows, calibrations "
                 f"{[r['calibration'] for r in before]} (want rows without one)")
    if not after or any(r["calibration"] != cal for r in after):
        sys.exit(f"{tracker}: positions after: {len(after)} rows, calibrations "
                 f"{[r['calibration'] for r in after]} (want {cal})")
    # 3D error of every stored position against the truth of its observation.
    truth = list(csv.DictReader(open(f"{work}/truth-{tracker}/truth.csv")))
    errors = {"": [], cal: []}
    for row in csv.DictReader(open(f"{work}/positions-{tracker}.csv")):
        k = int(row["observation_sequence"]) - 1
        if not 0 <= k < len(truth) or truth[k]["target_id"] != row["target_id"]:
            sys.exit(f"{tracker}: position {row['observation_sequence']} ({row['target_id']}) does "
                     f"not match the truth row {k + 1}")
        if row["calibration"] in errors:
            d = [float(row[f"ecef_{a}_m"]) - float(truth[k][f"true_ecef_{a}_m"]) for a in "xyz"]
            errors[row["calibration"]].append((float(truth[k]["true_range_m"]), math.hypot(*d)))
    b, a = errors[""], errors[cal]
    if len(b) < 10 or len(a) < 10:
        sys.exit(f"{tracker}: {len(b)} positions without a calibration, {len(a)} with {cal}: too few")
    # Per km of range too: the angular errors the calibration corrects grow with range, and the
    # compose scenario's target is at 200-400 m while this runs (README command 1: 1 km).
    b_mean, a_mean = (statistics.fmean(e for _, e in x) for x in (b, a))
    b_km, a_km = (statistics.fmean(e / r * 1000 for r, e in x) for x in (b, a))
    span = lambda x: f"{min(r for r, _ in x):.0f}-{max(r for r, _ in x):.0f} m"
    print(f"{tracker}: mean 3D error before calibration {b_mean:.3f} m ({len(b)} positions at "
          f"{span(b)}: {b_km:.2f} m per km of range), after {a_mean:.3f} m ({len(a)} positions "
          f"at {span(a)}: {a_km:.2f} m per km)")
    if b_km < 4.0 or a_km > 2.5 or a_km > b_km / 3:
        sys.exit(f"{tracker}: errors before {b_km:.2f} m per km, after {a_km:.2f} m per km: want "
                 f"before >= 4 (the scenario's errors show), after <= 2.5 and <= a third of before")
    print(f"CAL {tracker} {cal}")
PY
  cat "${work}/demo.log" "${work}/demo-check.txt" >&2
  fail "the demo's output"
}
grep -v '^CAL ' "${work}/demo-check.txt" | while IFS= read -r line; do log "demo: ${line}"; done
declare -A calibration
while read -r _ tracker name; do calibration[${tracker}]="${name}"; done < <(grep '^CAL ' "${work}/demo-check.txt")

# ---- 5. a crash of tracker-a's positioning --------------------------------------------------
ctl() { podman exec "$(name_of central-gateway)" ldstctl "$@" --server 127.0.0.1:50051; }
# newest_stamp TRACKER: stamp_ns of the newest position stored for TRACKER in the last 5 s (0: none;
# printed as the CSV has it: awk would print the number as 1.79808e+18).
newest_stamp() {
  ctl positions query --tracker "$1" --start now-5s --end now+1m --format csv 2>/dev/null |
    awk -F, 'NR == 1 { for (i = 1; i <= NF; i++) if ($i == "stamp_ns") c = i; next }
             $c + 0 > max + 0 { max = $c } END { print (max == "" ? 0 : max) }'
}
positioning="$(name_of tracker-a-positioning)"
restarts_before="$(podman inspect -f '{{.RestartCount}}' "${positioning}")"
init_pid="$(podman inspect -f '{{.State.Pid}}' "${positioning}")"
victim="$(pgrep -P "${init_pid}" -f '^ldst-positioning ' || true)"
[[ -n "${victim}" ]] || fail "no ldst-positioning under ${positioning}'s init (pid ${init_pid})"
kill_ns="$(date +%s%N)"
kill -KILL "${victim}"
t0=${SECONDS}
log "SIGKILL to ldst-positioning (pid ${victim}) of ${positioning}"
back_s="" positions_s=""
while ((SECONDS - t0 < 120)); do
  if [[ -z "${back_s}" && "$(podman inspect -f '{{.RestartCount}} {{.State.Running}}' "${positioning}")" == "$((restarts_before + 1)) true" ]]; then
    back_s=$((SECONDS - t0))
    started_ns="$(date -d "$(podman inspect -f '{{.State.StartedAt}}' "${positioning}" | sed 's/ +0000 UTC/ UTC/')" +%s%N)"
  fi
  if [[ -n "${back_s}" ]] && (($(newest_stamp tracker-a) > started_ns)); then
    positions_s=$((SECONDS - t0))
    break
  fi
  sleep 1
done
[[ -n "${back_s}" ]] || fail "${positioning} not restarted within 120 s ($(podman inspect -f '{{.State.Status}} restarts {{.RestartCount}}' "${positioning}"))"
[[ -n "${positions_s}" ]] || fail "${positioning} restarted after ${back_s} s, but no position of tracker-a stamped after its restart within 120 s"
((kill_ns < started_ns)) || fail "restart time before the kill"
log "tracker-a's positioning back ${back_s} s after the kill, new positions stored ${positions_s} s after it"
# The outage's observations are positioned after the restart (restart marks + the replay window):
# tracker-a has as many positions stamped inside its outage as tracker-b (same 10 Hz scenario).
# in_outage TRACKER: positions stored with kill_ns < stamp_ns < started_ns.
in_outage() {
  ctl positions query --tracker "$1" --start now-3m --end now+1m --all --format csv 2>/dev/null |
    awk -F, -v a="${kill_ns}" -v b="${started_ns}" '
      NR == 1 { for (i = 1; i <= NF; i++) if ($i == "stamp_ns") c = i; next }
      $c + 0 > a + 0 && $c + 0 < b + 0 { n++ } END { print n + 0 }'
}
sleep 2  # the replay's positions reach the store within a batch; tracker-b's too
outage_a="$(in_outage tracker-a)" outage_b="$(in_outage tracker-b)"
log "positions stamped in tracker-a's outage ($(((started_ns - kill_ns) / 1000000)) ms): tracker-a ${outage_a}, tracker-b ${outage_b}"
((outage_b > 0)) || fail "tracker-b has no position stamped inside tracker-a's outage"
((outage_a * 10 >= outage_b * 9)) || fail "tracker-a's outage observations were not positioned after its restart (${outage_a} positions stamped in the outage, tracker-b ${outage_b})"
(($(newest_stamp tracker-b) > kill_ns)) || fail "tracker-b stopped positioning while tracker-a's positioning restarted"

# ---- 6. down and up: the stores are kept ----------------------------------------------------
stored() { ctl trackers list --format csv | awk -F, -v t="$1" 'NR == 1 { for (i = 1; i <= NF; i++) if ($i == "target_positions_stored") c = i; next } $1 == t { print $c }'; }
first_stamp() {
  ctl positions query --tracker "$1" --start now-1h --end now+1m --page-size 1 --format csv 2>/dev/null |
    awk -F, 'NR == 1 { for (i = 1; i <= NF; i++) if ($i == "stamp_ns") c = i; next } { print $c; exit }'
}
declare -A stored_before first_before
for t in tracker-a tracker-b; do
  stored_before[${t}]="$(stored "${t}")" || fail "ldstctl trackers list"
  first_before[${t}]="$(first_stamp "${t}")" || fail "${t}: ldstctl positions query"
  [[ "${stored_before[${t}]:-0}" -gt 0 && -n "${first_before[${t}]}" ]] || fail "${t}: no positions stored before down"
done
down || {
  cat "${work}/down.log" >&2
  fail "docker-compose down"
}
[[ -z "$(podman ps -a -q --filter "label=com.docker.compose.project=${project}")" ]] || fail "containers left after down"
healthy2_s="$(up --scale demo=0)"
log "up again (volumes kept, no demo): all healthy ${healthy2_s} s after up"
for t in tracker-a tracker-b; do
  now_stored="$(stored "${t}")" || fail "ldstctl trackers list after down/up"
  now_first="$(first_stamp "${t}")" || fail "${t}: ldstctl positions query after down/up"
  current="$(ctl calibrations get current --tracker "${t}" --format csv | awk -F, 'NR == 2 { print $1 }')" ||
    fail "${t}: no current calibration after down/up (the demo's was ${calibration[${t}]})"
  ((now_stored >= stored_before[${t}])) || fail "${t}: ${now_stored} positions stored after down/up, ${stored_before[${t}]} before"
  [[ "${now_first}" == "${first_before[${t}]}" ]] || fail "${t}: the oldest stored position is ${now_first}, was ${first_before[${t}]}"
  [[ "${current}" == "${calibration[${t}]}" ]] || fail "${t}: current calibration after down/up '${current}', the demo's was '${calibration[${t}]}'"
  log "${t}: after down/up ${now_stored} positions stored (${stored_before[${t}]} before down, oldest kept), current calibration ${current}"
done

log "figures: image build ${build_s} s, all healthy ${healthy_s} s after up (${healthy2_s} s after the second up), tracker-a positioning back ${back_s} s and positioning ${positions_s} s after SIGKILL, stage $((SECONDS - stage_start)) s"
log "passed"
