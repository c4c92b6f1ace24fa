#!/usr/bin/env bash
# deploy/run-network.sh: the local tracker network on loopback, driven through the gRPC API.
#
# Starts ldst-positioning, ldst-calibration and ldst-gateway (loopback Cyclone config from
# deploy/env.sh, a DDS domain id of its own, gRPC on 127.0.0.1 and a free port, databases and
# logs in a temp folder), waits for the gateway's health to be SERVING, creates the scenario's
# reference points through the API (ldstctl), then plays the simulated tracker twice with the
# same seed (ldst-ingest --source sim):
#   session 1: no calibration yet -> the uncalibrated positions;
#   session 2: a calibration run in collect mode (ldstctl runs create --wait) while it plays ->
#              the positions after the calibration carry its name.
# It prints each target's 3D position error at ranges around 1 km before and after the
# calibration (truth: `ldst simulate` with the same scenario and seed; positions matched to the
# truth by observation_sequence), runs `ldst reproduce` into the same out folder, says where
# everything was written, and stops every process it started (trap on EXIT; each child also gets
# SIGTERM if this script dies). Exit 0 on success, 1 on a failure, 2 on bad usage.
#
# usage: deploy/run-network.sh [--build-dir DIR] [--out DIR] [--scenario paper:12|FILE]
#            [--seed S] [--speed F] [--collect N] [--domain N] [--reproduce-runs N]
#            [--config-dir DIR] [--max-seconds S] [--http-listen ADDR] [--hold S]
set -euo pipefail

# shellcheck source=deploy/env.sh
source "$(dirname "${BASH_SOURCE[0]}")/env.sh"

build_dir="${LDST_BUILD_DIR:-${LDST_REPO_ROOT}/build}"
out_dir=""
scenario="paper:12"
seed=1
speed=4          # paper:12 lasts 100 s of simulated time: 25 s per session at 4x
collect=40       # reference sightings for the calibration run (2 points at 1 Hz: 20 s)
domain=""
reproduce_runs=100
config_dir="${LDST_REPO_ROOT}/deploy/config"
max_seconds=300  # hard bound on the whole run
tracker="tracker-1"
http_listen=""   # the gateway's web view (services/gateway/web); "" = off
hold=0           # seconds the network stays up after the job, for the web page

usage() {
  sed -n '2,22p' "${BASH_SOURCE[0]}" | sed 's/^# \{0,1\}//'
  cat <<EOF

options (defaults):
  --build-dir DIR       where the binaries were built (${build_dir})
  --out DIR             reports, positions, logs and databases (a new temp folder)
  --scenario SPEC       paper:1..13 or a scenario JSON file (${scenario})
  --seed S              simulation seed, the same for truth and both sessions (${seed})
  --speed F             ingest speed factor (${speed})
  --collect N           reference sightings the calibration run collects (${collect})
  --domain N            DDS domain id (random in [1, 200])
  --reproduce-runs N    Monte Carlo runs of \`ldst reproduce\`; 0 = skip it (${reproduce_runs})
  --config-dir DIR      service configs positioning.json, calibration.json, gateway.json,
                        ingest.json (${config_dir})
  --max-seconds S       give up (and clean up) after this long (${max_seconds})
  --http-listen ADDR    serve the web view on ADDR (127.0.0.1:PORT; port 0 = free); off by default
  --hold S              keep the network (and the page) up S seconds after the job (${hold})
EOF
}

die_usage() {
  echo "run-network: $*" >&2
  exit 2
}

while (($# > 0)); do
  case "$1" in
    --build-dir) build_dir="${2:?--build-dir needs a value}"; shift 2 ;;
    --out) out_dir="${2:?--out needs a value}"; shift 2 ;;
    --scenario) scenario="${2:?--scenario needs a value}"; shift 2 ;;
    --seed) seed="${2:?--seed needs a value}"; shift 2 ;;
    --speed) speed="${2:?--speed needs a value}"; shift 2 ;;
    --collect) collect="${2:?--collect needs a value}"; shift 2 ;;
    --domain) domain="${2:?--domain needs a value}"; shift 2 ;;
    --reproduce-runs) reproduce_runs="${2:?--reproduce-runs needs a value}"; shift 2 ;;
    --config-dir) config_dir="${2:?--config-dir needs a value}"; shift 2 ;;
    --max-seconds) max_seconds="${2:?--max-seconds needs a value}"; shift 2 ;;
    --http-listen) http_listen="${2:?--http-listen needs a value}"; shift 2 ;;
    --hold) hold="${2:?--hold needs a value}"; shift 2 ;;
    -h | --help) usage; exit 0 ;;
    *) die_usage "unknown option '$1' (see --help)" ;;
  esac
done

[[ "${seed}" =~ ^[0-9]+$ ]] || die_usage "--seed must be a non-negative integer, got '${seed}'"
[[ "${collect}" =~ ^[0-9]+$ ]] || die_usage "--collect must be an integer, got '${collect}'"
[[ "${reproduce_runs}" =~ ^[0-9]+$ ]] || die_usage "--reproduce-runs must be an integer"
[[ "${max_seconds}" =~ ^[0-9]+$ ]] || die_usage "--max-seconds must be an integer"
[[ "${hold}" =~ ^[0-9]+$ ]] || die_usage "--hold must be an integer"
[[ -z "${http_listen}" || "${http_listen}" == 127.0.0.1:* ]] || die_usage "--http-listen must be 127.0.0.1:PORT"
[[ "${speed}" =~ ^[0-9]+([.][0-9]+)?$ ]] || die_usage "--speed must be a positive number, got '${speed}'"
if [[ -z "${domain}" ]]; then
  # A random domain in [1, 200] that no other run holds: the lock file stays locked (by this
  # script and its children) while the network runs, so concurrent runs and tests that use the
  # same lock never share a domain.
  for _ in $(seq 400); do
    candidate=$((RANDOM % 200 + 1))
    exec {domain_lock_fd}>"${TMPDIR:-/tmp}/ldst-dds-domain-${candidate}.lock"
    if flock -n "${domain_lock_fd}"; then
      domain="${candidate}"
      break
    fi
    exec {domain_lock_fd}>&-
  done
  [[ -n "${domain}" ]] || { echo "run-network: no free DDS domain id in [1, 200]" >&2; exit 1; }
fi
if ! [[ "${domain}" =~ ^[0-9]+$ ]] || ((domain > 230)); then
  die_usage "--domain must be in [0, 230], got '${domain}'"
fi
[[ "${CYCLONEDDS_URI}" == *loopback* ]] || die_usage "CYCLONEDDS_URI=${CYCLONEDDS_URI} is not the loopback config"

bin() {  # bin NAME FOLDER: the built binary or a clear failure
  local path="${build_dir}/services/$2/$1"
  if [[ ! -x "${path}" ]]; then
    echo "run-network: ${path} is not built (build it: ninja -C ${build_dir} $1)" >&2
    exit 1
  fi
  echo "${path}"
}
ldst_bin="$(bin ldst ldst)"
ldstctl_bin="$(bin ldstctl ldstctl)"
ingest_bin="$(bin ldst-ingest ingest)"
positioning_bin="$(bin ldst-positioning positioning)"
calibration_bin="$(bin ldst-calibration calibration)"
gateway_bin="$(bin ldst-gateway gateway)"

if [[ -z "${out_dir}" ]]; then
  out_dir="$(mktemp -d "${TMPDIR:-/tmp}/ldst-network.XXXXXX")"
fi
mkdir -p "${out_dir}/logs" "${out_dir}/db"
out_dir="$(cd "${out_dir}" && pwd -P)"
logs="${out_dir}/logs"
started_at=${SECONDS}

# ---- processes: started here, stopped here ----------------------------------------------------
declare -A pids=()      # name -> pid of every process this script started
declare -A stopped=()   # name -> exit code once reaped
cleaning=0

stop_all() {
  local name pid code deadline
  for name in "${!pids[@]}"; do
    pid="${pids[${name}]}"
    [[ -n "${stopped[${name}]:-}" ]] && continue
    kill -TERM "${pid}" 2>/dev/null || true
  done
  deadline=$((SECONDS + 8))
  for name in "${!pids[@]}"; do
    pid="${pids[${name}]}"
    [[ -n "${stopped[${name}]:-}" ]] && continue
    while kill -0 "${pid}" 2>/dev/null && ((SECONDS < deadline)); do sleep 0.1; done
    if kill -0 "${pid}" 2>/dev/null; then
      ldst_log "run-network: ${name} (pid ${pid}) ignored SIGTERM for 8 s: SIGKILL"
      kill -KILL "${pid}" 2>/dev/null || true
    fi
    code=0
    wait "${pid}" 2>/dev/null || code=$?
    stopped[${name}]="${code}"
  done
}

on_exit() {
  local rc=$?
  ((cleaning)) && return
  cleaning=1
  trap - INT TERM
  stop_all
  local name unclean=0
  for name in "${!stopped[@]}"; do
    if [[ "${stopped[${name}]}" != 0 && "${name}" != ingest* ]]; then
      ldst_log "run-network: ${name} ended with exit ${stopped[${name}]}, not 0 (log ${logs}/${name}.log)"
      unclean=1
    fi
  done
  if ((rc == 0 && unclean)); then
    rc=1
  fi
  if ((rc != 0)); then
    ldst_log "run-network: FAILED (exit ${rc}); logs in ${logs}"
    for name in "${!pids[@]}"; do
      echo "----- tail of ${logs}/${name}.log -----" >&2
      tail -n 8 "${logs}/${name}.log" >&2 2>/dev/null || true
    done
  fi
  exit "${rc}"
}
trap on_exit EXIT
trap 'exit 130' INT
trap 'exit 143' TERM

# start NAME COMMAND...: runs it in the background, stdout/stderr to logs/NAME.{out,log}; the
# child gets SIGTERM if this script dies (setpriv --pdeathsig), so nothing outlives it.
start() {
  local name="$1"
  shift
  setpriv --pdeathsig TERM -- "$@" >"${logs}/${name}.out" 2>"${logs}/${name}.log" </dev/null &
  pids[${name}]=$!
  ldst_log "started ${name} (pid $!): $*"
}

check_alive() {
  local name
  for name in "$@"; do
    if ! kill -0 "${pids[${name}]}" 2>/dev/null; then
      echo "run-network: ${name} exited early; log ${logs}/${name}.log:" >&2
      tail -n 20 "${logs}/${name}.log" >&2 || true
      exit 1
    fi
  done
}

time_left() {
  echo $((max_seconds - (SECONDS - started_at)))
}

# wait_exit NAME SECONDS: waits for a process to end by itself; its exit code in stopped[NAME].
wait_exit() {
  local name="$1" limit="$2" pid="${pids[$1]}" code=0
  local deadline=$((SECONDS + limit))
  while kill -0 "${pid}" 2>/dev/null; do
    if ((SECONDS >= deadline)); then
      echo "run-network: ${name} still running after ${limit} s" >&2
      exit 1
    fi
    check_alive positioning calibration gateway
    sleep 0.2
  done
  wait "${pid}" || code=$?
  stopped[${name}]="${code}"
  if ((code != 0)); then
    echo "run-network: ${name} exited with ${code}; log ${logs}/${name}.log:" >&2
    tail -n 20 "${logs}/${name}.log" >&2 || true
    exit 1
  fi
}

# The example config of a service (deploy/config/NAME.json) when there is one; flags override it.
declare -A config_of=()
for name in positioning calibration gateway ingest; do
  if [[ -f "${config_dir}/${name}.json" ]]; then
    config_of[${name}]="${config_dir}/${name}.json"
  fi
done
config_args() {  # config_args NAME: "--config FILE" one word a line, or nothing
  if [[ -n "${config_of[$1]:-}" ]]; then
    printf '%s\n' --config "${config_of[$1]}"
  fi
}

# ldstctl GROUP VERB [args]: against this network's gateway (the options follow the verb).
ctl() {
  local group="$1" verb="$2"
  shift 2
  "${ldstctl_bin}" "${group}" "${verb}" --server "${server}" "$@"
}

# ---- the truth ----------------------------------------------------------------------------------
sim_dir="${out_dir}/sim"
"${ldst_bin}" simulate --scenario "${scenario}" --seed "${seed}" --out "${sim_dir}" >"${logs}/simulate.log"
ldst_log "truth: $(cat "${logs}/simulate.log")"

# ---- the services -------------------------------------------------------------------------------
common=(--domain "${domain}" --log-level info)
mapfile -t cfg < <(config_args positioning)
# --include-references 1: reference sightings are positioned and published too (target_id
# empty), so the web page plots each reference point's residuals before the calibration and
# after it; the error figures below are of the target positions only.
start positioning "${positioning_bin}" "${cfg[@]}" "${common[@]}" --include-references 1
mapfile -t cfg < <(config_args calibration)
start calibration "${calibration_bin}" "${cfg[@]}" "${common[@]}" --db "${out_dir}/db/calibration.db"
mapfile -t cfg < <(config_args gateway)
web_args=()
if [[ -n "${http_listen}" ]]; then
  web_args=(--http-listen "${http_listen}" --http-root "${LDST_REPO_ROOT}/services/gateway/web/page")
fi
start gateway "${gateway_bin}" "${cfg[@]}" "${common[@]}" --db "${out_dir}/db/gateway.db" \
  --listen 127.0.0.1:0 "${web_args[@]}"

port=""
deadline=$((SECONDS + 20))
while [[ -z "${port}" ]]; do
  if [[ -f "${logs}/gateway.out" ]]; then
    port="$(sed -n 's/^listening on 127\.0\.0\.1:\([0-9][0-9]*\)$/\1/p' "${logs}/gateway.out" | head -n 1)"
  fi
  [[ -n "${port}" ]] && break
  check_alive gateway positioning calibration
  if ((SECONDS >= deadline)); then
    echo "run-network: the gateway did not print 'listening on 127.0.0.1:PORT' within 20 s" >&2
    exit 1
  fi
  sleep 0.1
done
server="127.0.0.1:${port}"
ctl health check --wait 20s >/dev/null
ldst_log "gateway SERVING on ${server} (DDS domain ${domain}, out ${out_dir})"
web_url=""
if [[ -n "${http_listen}" ]]; then
  web_url="$(sed -n 's/^web page: \(https\?:.*\)$/\1/p' "${logs}/gateway.out" | head -n 1)"
  echo "== web page: ${web_url} (open it now to watch the run)"
fi

# ---- reference points through the API ---------------------------------------------------------
echo "== reference points (created through the gRPC API from ${sim_dir}/references.csv)"
ctl reference-points create --from-csv "${sim_dir}/references.csv" --skip-existing
echo

session_seconds="$("${LDST_PYTHON}" -c '
import csv, sys
rows = list(csv.DictReader(open(sys.argv[1])))
print(int(float(rows[-1]["stamp_s"]) / float(sys.argv[2])) + 1)' "${sim_dir}/observations.csv" "${speed}")"

mapfile -t cfg < <(config_args ingest)
ingest_args=("${cfg[@]}" "${common[@]}" --tracker "${tracker}" --source sim
             --scenario "${scenario}" --seed "${seed}" --speed "${speed}" --exit-when-done)

# ---- session 1: uncalibrated ----------------------------------------------------------------------
ldst_log "session 1 (no calibration): about ${session_seconds} s"
start ingest-1 "${ingest_bin}" "${ingest_args[@]}"
wait_exit ingest-1 $((session_seconds + 30))
sleep 1.5  # positioning -> gateway drain
# Simulated stamps run ahead of the wall clock at --speed > 1 (session_start + stamp_s): the
# queries end far in the future, not at "now" (the API's default end).
query=(positions query --tracker "${tracker}" --all --page-size 1000 --end now+24h --deadline 30s)
ctl "${query[@]}" --format csv >"${out_dir}/positions-session1.csv"
count_rows() {  # count_rows CSV: "N target positions, M reference sightings" (target_id: column 4)
  awk -F, 'NR > 1 { if ($4 == "") r++; else t++ } END { printf "%d target positions, %d reference sightings", t, r }' "$1"
}
ldst_log "session 1: $(count_rows "${out_dir}/positions-session1.csv") stored"

# ---- session 2: a calibration run while the tracker plays ---------------------------------------
ldst_log "session 2 (calibration run collecting ${collect} reference sightings): about ${session_seconds} s"
start ingest-2 "${ingest_bin}" "${ingest_args[@]}"
echo "== calibration run (ldstctl runs create --wait)"
wait_limit=$(($(time_left) > 10 ? $(time_left) : 10))
ctl runs create --tracker "${tracker}" --model paper --collect "${collect}" --collect-timeout 60s \
  --wait --deadline "${wait_limit}s" --format json >"${out_dir}/run.json"
json_field() {  # json_field FILE KEY
  "${LDST_PYTHON}" -c 'import json, sys; print(json.load(open(sys.argv[1]))[sys.argv[2]])' "$1" "$2"
}
run_name="$(json_field "${out_dir}/run.json" name)"
calibration_name="$(json_field "${out_dir}/run.json" calibration)"
[[ -n "${calibration_name}" ]] || { echo "run-network: run ${run_name} has no calibration" >&2; exit 1; }
ctl runs get "${run_name}"
echo
echo "== calibration ${calibration_name}"
ctl calibrations get "${calibration_name}"
ctl calibrations get "${calibration_name}" --format json >"${out_dir}/calibration.json"
echo
wait_exit ingest-2 $((session_seconds + 30))
sleep 1.5
ctl "${query[@]}" --format csv >"${out_dir}/positions-all.csv"
ctl "${query[@]}" --format geojson >"${out_dir}/positions.geojson"
echo "== trackers"
ctl trackers list
echo

# ---- errors at ~1 km, before and after ------------------------------------------------------------
echo "== position error at ranges around 1 km (3D, metres; truth: ldst simulate --seed ${seed})"
"${LDST_PYTHON}" - "${sim_dir}/truth.csv" "${out_dir}/positions-session1.csv" \
  "${out_dir}/positions-all.csv" "${calibration_name}" >"${out_dir}/errors.txt" <<'PY'
import csv, math, statistics, sys

truth_path, before_path, all_path, calibration = sys.argv[1:5]
truth = list(csv.DictReader(open(truth_path)))  # truth[i] belongs to observation sequence i + 1
BAND_M = (950.0, 1050.0)


def errors(rows):
    """target -> [(true range, 3D error)] for positions near 1 km, matched by observation_sequence."""
    out = {}
    for row in rows:
        k = int(row["observation_sequence"]) - 1
        if not 0 <= k < len(truth) or truth[k]["target_id"] != row["target_id"]:
            sys.exit(f"position {row['observation_sequence']} ({row['target_id']}) does not match "
                     f"the truth row {k + 1}: cannot compare")
        t = truth[k]
        true_range = float(t["true_range_m"])
        if not BAND_M[0] <= true_range <= BAND_M[1]:
            continue
        d = [float(row[f"ecef_{a}_m"]) - float(t[f"true_ecef_{a}_m"]) for a in "xyz"]
        out.setdefault(row["target_id"], []).append((true_range, math.sqrt(sum(v * v for v in d))))
    return out


# Target positions only: reference sightings (target_id empty) are for the web page's residuals.
before_rows = [r for r in csv.DictReader(open(before_path)) if r["target_id"] and r["calibration"] == ""]
after_rows = [r for r in csv.DictReader(open(all_path)) if r["target_id"] and r["calibration"] == calibration]
before, after = errors(before_rows), errors(after_rows)
if not before or not after:
    sys.exit(f"no positions near 1 km to compare (before: {len(before_rows)} rows, after: "
             f"{len(after_rows)} rows with {calibration})")
print(f"{'target':8} {'n':>4} {'before mean':>12} {'before @1km':>12} {'after mean':>11} {'after @1km':>11}")
lines = []
for target in sorted(set(before) | set(after)):
    b, a = before.get(target, []), after.get(target, [])
    if not b or not a:
        sys.exit(f"target {target}: positions near 1 km missing before ({len(b)}) or after ({len(a)})")
    b_at = min(b, key=lambda e: abs(e[0] - 1000.0))[1]
    a_at = min(a, key=lambda e: abs(e[0] - 1000.0))[1]
    b_mean = statistics.fmean(e[1] for e in b)
    a_mean = statistics.fmean(e[1] for e in a)
    print(f"{target:8} {len(a):>4} {b_mean:>12.3f} {b_at:>12.3f} {a_mean:>11.3f} {a_at:>11.3f}")
    lines.append(f"before calibration: {target} error at 1 km {b_at:.3f} m "
                 f"(mean {b_mean:.3f} m over {len(b)} sightings at {BAND_M[0]:.0f}-{BAND_M[1]:.0f} m)")
    lines.append(f"after calibration: {target} error at 1 km {a_at:.3f} m "
                 f"(mean {a_mean:.3f} m over {len(a)} sightings at {BAND_M[0]:.0f}-{BAND_M[1]:.0f} m)")
print()
print("\n".join(lines))
PY
cat "${out_dir}/errors.txt"
echo

# ---- the offline reproduction -----------------------------------------------------------------
if [[ -n "${web_url}" ]] && ((hold > 0)); then
  ldst_log "the network and the web page (${web_url}) stay up for ${hold} s (--hold)"
  sleep "${hold}"
fi
stop_all  # the network's work is done; free the cores for the reproduction
if ((reproduce_runs > 0)); then
  ldst_log "ldst reproduce --runs ${reproduce_runs} --out ${out_dir}/reproduce"
  "${ldst_bin}" reproduce --runs "${reproduce_runs}" --out "${out_dir}/reproduce" >"${logs}/reproduce.log" 2>&1 || {
    echo "run-network: ldst reproduce failed; see ${logs}/reproduce.log" >&2
    tail -n 20 "${logs}/reproduce.log" >&2
    exit 1
  }
fi

echo "== written"
echo "out folder:        ${out_dir}"
echo "position errors:   ${out_dir}/errors.txt"
echo "calibration:       ${out_dir}/calibration.json (run: ${out_dir}/run.json)"
echo "positions:         ${out_dir}/positions-session1.csv, ${out_dir}/positions-all.csv, ${out_dir}/positions.geojson"
echo "truth:             ${sim_dir}/truth.csv"
if ((reproduce_runs > 0)); then
  checks="$("${LDST_PYTHON}" -c 'import json, sys; print("all checks pass" if json.load(open(sys.argv[1]))["all_checks_pass"] else "SOME CHECKS FAIL")' "${out_dir}/reproduce/summary.json")"
  echo "report:            ${out_dir}/reproduce/summary.md (summary.json beside it; ${checks})"
  echo "figures:           $(find "${out_dir}/reproduce" -maxdepth 1 -name '*.svg' -printf '%f\n' | sort | tr '\n' ' ')(in ${out_dir}/reproduce)"
fi
echo "logs:              ${logs}"
[[ -z "${web_url}" ]] || echo "web page:          ${web_url} (served while the network ran)"
echo "run-network: OK in $((SECONDS - started_at)) s"
