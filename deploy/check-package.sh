#!/usr/bin/env bash
# deploy/check-package.sh [BUILD_DIR]: CI stage `package`: the Debian package alone, installed
# and run the way a user does, in a fresh container (nothing of the source tree but the .deb).
#
#   1. cpack in BUILD_DIR (already built: nothing is recompiled) makes ldst_<ver>_amd64.deb; its
#      control data is checked (Depends from dpkg-shlibdeps, conffiles, the files it must ship);
#   2. the container engine (deploy/containers/engine.sh: podman, the local debian:12 image);
#   3. a container from docker.io/library/debian:12 on podman's default network (apt needs the
#      mirror): the .deb copied in (podman cp) and `apt-get install ./ldst_<ver>_amd64.deb`
#      timed, then the test's own tools (curl, systemd for systemd-analyze), committed to a
#      temporary image;
#   4. from that image, a container with `--network none` (DDS and HTTP on its own lo only) runs
#      the check below from installed paths only, and prints its figures;
#   5. the temporary image and containers are removed (trap: also on failure).
#
# The check inside the container (as root; the services run as the package's user ldst, with
# the package's configs and no CYCLONEDDS_URI: their default must be the installed loopback
# config):
#   - /usr/share/doc/ldst/copyright is DEP-5; `systemd-analyze verify` accepts the installed
#     units (the template as ldst-ingest@tracker-1);
#   - every program's --help runs from /usr/bin; ldst-gateway --help names /usr/share/ldst/web
#     and /usr/share/ldst/cyclonedds/loopback.xml as its defaults;
#   - ldst-positioning, ldst-calibration, ldst-gateway (--http-listen 127.0.0.1:8080) and
#     ldst-ingest with the installed example /usr/share/ldst/config/ingest.json (one simulated
#     tracker, 4x real time); reference points from `ldst simulate` through ldstctl;
#   - the page is served: /, /app.js and /api/v1/trackers (curl, inside the container);
#   - `ldstctl runs create --wait` calibrates tracker-1;
#   - ldst-probe sees every process with /etc/ldst/host.env's settings (nothing exported), and
#     with none (--host-env ""): the installed loopback default;
#   - every service stops cleanly (exit 0 on SIGTERM);
#   - `apt-get purge ldst` after `systemctl enable ldst-gateway ldst-ingest@tracker-1`: no unit
#     link, mask or deb-systemd-helper state left, /var/lib/ldst and /etc/ldst gone, the user
#     ldst kept but locked and expired.
# Figures: install time, time to the first stored position, the calibration, probe results.
# Exit 0 when every check passed, 1 otherwise. As root (podman's rootful engine).
set -euo pipefail

# shellcheck source=deploy/env.sh
source "$(dirname "${BASH_SOURCE[0]}")/env.sh"
cd "${LDST_REPO_ROOT}"

build_dir="${1:-build}"
[[ "${build_dir}" == /* ]] || build_dir="${LDST_REPO_ROOT}/${build_dir}"
base=docker.io/library/debian:12

fail() {
  ldst_log "check-package: FAILED: $*"
  exit 1
}

# ---- 1. the package -----------------------------------------------------------------------
[[ -f "${build_dir}/CPackConfig.cmake" ]] || fail "${build_dir} is not a configured build (CPackConfig.cmake missing)"
rm -f "${build_dir}"/ldst_*.deb
(cd "${build_dir}" && cpack -G DEB >"${build_dir}/cpack.log" 2>&1) || {
  tail -n 40 "${build_dir}/cpack.log" >&2
  fail "cpack (log ${build_dir}/cpack.log)"
}
debs=("${build_dir}"/ldst_*_amd64.deb)
[[ -f "${debs[0]}" ]] || fail "cpack made no ldst_*_amd64.deb in ${build_dir}"
deb="${debs[0]}"
ldst_log "check-package: built $(basename "${deb}") ($(du -h "${deb}" | cut -f1))"
dpkg-deb --contents "${deb}" >"${build_dir}/deb-contents.txt"
depends="$(dpkg-deb --field "${deb}" Depends)"
ldst_log "check-package: Depends: ${depends}"
for lib in libddsc0debian libgrpc++ libprotobuf libsqlite3 libgeographiclib init-system-helpers; do
  [[ "${depends}" == *"${lib}"* ]] || fail "Depends lacks ${lib}"
done
conffiles="$(dpkg-deb --ctrl-tarfile "${deb}" | tar -xO ./conffiles)"
for f in host.env gateway.json calibration.json positioning.json ingest-tracker-1.json cot.json; do
  grep -qx "/etc/ldst/${f}" <<<"${conffiles}" || fail "conffiles lacks /etc/ldst/${f}"
done
for f in ./usr/bin/ldst-gateway ./usr/bin/ldst-probe ./usr/bin/ldst-cot ./usr/lib/systemd/system/ldst-ingest@.service \
  ./usr/lib/systemd/system/ldst-cot.service \
  ./usr/lib/systemd/system/ldst-.service.d/10-ldst.conf ./usr/share/ldst/cyclonedds/loopback.xml \
  ./usr/share/ldst/config/ingest.json ./etc/ldst/host.env ./usr/share/ldst/web/index.html \
  ./usr/share/doc/ldst/copyright; do
  grep -q " ${f}\$" "${build_dir}/deb-contents.txt" || fail "the package lacks ${f}"
done
# No path of the build machine in the binaries' defaults (the installed data is found at run
# time, relative to /usr/bin).
if dpkg-deb --fsys-tarfile "${deb}" | tar -xO ./usr/bin/ldst-gateway | grep -q -a "/usr/local/share/ldst"; then
  fail "ldst-gateway names /usr/local/share/ldst"
fi

# ---- 2. the engine ------------------------------------------------------------------------
bash deploy/containers/engine.sh || fail "deploy/containers/engine.sh"

# ---- 3. installed in a fresh container ------------------------------------------------------
tag="ldst-package-test-$$"
image="localhost/${tag}:latest"
cleanup() {
  podman rm -f "${tag}-install" "${tag}-run" >/dev/null 2>&1 || true
  podman rmi -f "${image}" >/dev/null 2>&1 || true
}
trap cleanup EXIT
deb_name="$(basename "${deb}")"
podman create --name "${tag}-install" "${base}" bash -c "
  set -euo pipefail
  export DEBIAN_FRONTEND=noninteractive
  cd /tmp
  apt-get update >/tmp/apt-update.log 2>&1 || { tail -n 20 /tmp/apt-update.log; exit 1; }
  start=\$(date +%s.%N)
  apt-get install -y --no-install-recommends ./${deb_name} >/tmp/apt-install.log 2>&1 ||
    { tail -n 30 /tmp/apt-install.log; exit 1; }
  end=\$(date +%s.%N)
  echo \"figure: apt-get install ./${deb_name} in a fresh ${base}:\" \
    \"\$(awk -v a=\"\${start}\" -v b=\"\${end}\" 'BEGIN { printf \"%.1f\", b - a }') s,\" \
    \"\$(grep -c '^Setting up' /tmp/apt-install.log) packages set up (downloads from the mirror included)\"
  rm -f ./${deb_name}
  # The test's own tools, not the package's: curl (the page), systemd (systemd-analyze verify).
  apt-get install -y --no-install-recommends curl systemd >/tmp/apt-tools.log 2>&1 ||
    { tail -n 30 /tmp/apt-tools.log; exit 1; }
  rm -rf /var/lib/apt/lists/*" >/dev/null || fail "podman create"
podman cp "${deb}" "${tag}-install:/tmp/${deb_name}" || fail "podman cp ${deb}"
install_log="${build_dir}/package-install.log"
podman start --attach "${tag}-install" >"${install_log}" 2>&1 || {
  cat "${install_log}" >&2
  fail "installing ${deb_name} in a fresh ${base} container (log ${install_log})"
}
grep '^figure:' "${install_log}" | sed 's/^figure: /[ldst] check-package: /' >&2
podman commit --quiet "${tag}-install" "${image}" >/dev/null || fail "podman commit"

# ---- 4. the network from installed paths, with no network --------------------------------
run_log="${build_dir}/package-run.log"
rc=0
podman run --name "${tag}-run" --network none -i "${image}" bash -s >"${run_log}" 2>&1 <<'INSIDE' || rc=$?
set -euo pipefail
step() { echo "== $*"; }
die() { echo "FAIL: $*"; for f in /tmp/t/*.log; do echo "--- ${f}"; tail -n 15 "${f}"; done; exit 1; }
now() { date +%s.%N; }
since() { awk -v a="$1" -v b="$(now)" 'BEGIN { printf "%.2f", b - a }'; }
unset CYCLONEDDS_URI LDST_DOMAIN LDST_SITE
mkdir -p /tmp/t
chmod 0777 /tmp/t

step "copyright"
head -n 1 /usr/share/doc/ldst/copyright | grep -qx 'Format: https://www.debian.org/doc/packaging-manuals/copyright-format/1.0/' ||
  die "/usr/share/doc/ldst/copyright is not DEP-5"
grep -q '^Files: \*' /usr/share/doc/ldst/copyright || die "copyright: no Files: * paragraph"

step "systemd-analyze verify"
ln -s /usr/lib/systemd/system/ldst-ingest@.service /tmp/t/ldst-ingest@tracker-1.service
if ! SYSTEMD_LOG_LEVEL=notice systemd-analyze verify --man=no /usr/lib/systemd/system/ldst-gateway.service \
    /usr/lib/systemd/system/ldst-calibration.service /usr/lib/systemd/system/ldst-positioning.service \
    /usr/lib/systemd/system/ldst-cot.service /tmp/t/ldst-ingest@tracker-1.service >/tmp/t/verify.out 2>&1 || [ -s /tmp/t/verify.out ]; then
  cat /tmp/t/verify.out
  die "systemd-analyze verify"
fi
echo "figure: systemd-analyze verify: 4 units + ldst-ingest@tracker-1 clean"

step "installed programs and their defaults"
for program in ldst-ingest ldst-positioning ldst-calibration ldst-gateway ldstctl ldst ldst-probe ldst-cot; do
  "/usr/bin/${program}" --help >/dev/null || die "/usr/bin/${program} --help exited $?"
done
ldst-gateway --help >/tmp/t/gateway-help.txt
grep -qx '  http.root:      /usr/share/ldst/web' /tmp/t/gateway-help.txt || die "gateway's http.root default: $(grep http.root: /tmp/t/gateway-help.txt)"
grep -q '^  CYCLONEDDS_URI: file:///usr/share/ldst/cyclonedds/loopback.xml ' /tmp/t/gateway-help.txt ||
  die "the default CYCLONEDDS_URI: $(grep 'CYCLONEDDS_URI:' /tmp/t/gateway-help.txt)"
ldst-probe --help | grep -q '/etc/ldst/host.env' || die "ldst-probe --help does not mention /etc/ldst/host.env"

step "the network (as user ldst, the package's configs, no CYCLONEDDS_URI)"
declare -A pids=()
start() {  # start NAME COMMAND...
  local name="$1"
  shift
  # setpriv execs the service as ldst (runuser would stay its parent and turn a SIGTERM into 143).
  setpriv --reuid=ldst --regid=ldst --init-groups -- "$@" >"/tmp/t/${name}.out" 2>"/tmp/t/${name}.log" </dev/null &
  pids[${name}]=$!
}
setpriv --reuid=ldst --regid=ldst --init-groups -- ldst simulate --scenario paper:12 --seed 1 --out /tmp/sim >/tmp/t/simulate.log 2>&1 ||
  die "ldst simulate"
start positioning ldst-positioning --config /etc/ldst/positioning.json
start calibration ldst-calibration --config /etc/ldst/calibration.json
start gateway ldst-gateway --config /etc/ldst/gateway.json --http-listen 127.0.0.1:8080
ctl() { ldstctl "$1" "$2" --server 127.0.0.1:50051 "${@:3}"; }
ctl health check --wait 30s >/dev/null || die "the gateway is not SERVING"
ctl reference-points create --from-csv /tmp/sim/references.csv --skip-existing >/tmp/t/refs.log 2>&1 ||
  die "reference points"
started=$(now)
start ingest ldst-ingest --config /usr/share/ldst/config/ingest.json
first=""
for _ in $(seq 300); do
  # Exits non-zero until the gateway knows tracker-1.
  n=$({ ctl positions query --tracker tracker-1 --all --end now+24h --format csv 2>/dev/null || true; } |
    tail -n +2 | wc -l)
  if [ "${n}" -gt 0 ]; then first=$(since "${started}"); break; fi
  sleep 0.1
done
[ -n "${first}" ] || die "no position stored within 30 s of ingest's start"
echo "figure: time from ingest's start to the first stored position: ${first} s"

step "the page"
curl -fsS http://127.0.0.1:8080/ -o /tmp/t/index.html || die "GET /"
cmp -s /tmp/t/index.html /usr/share/ldst/web/index.html || die "GET / is not /usr/share/ldst/web/index.html"
curl -fsS http://127.0.0.1:8080/app.js -o /tmp/t/app.js || die "GET /app.js"
cmp -s /tmp/t/app.js /usr/share/ldst/web/app.js || die "GET /app.js is not the installed app.js"
curl -fsS http://127.0.0.1:8080/api/v1/trackers -o /tmp/t/trackers.json || die "GET /api/v1/trackers"
grep -q '"tracker-1"' /tmp/t/trackers.json || die "/api/v1/trackers lacks tracker-1: $(head -c 300 /tmp/t/trackers.json)"
echo "figure: page: / $(stat -c %s /tmp/t/index.html) B, /app.js $(stat -c %s /tmp/t/app.js) B, /api/v1/trackers $(stat -c %s /tmp/t/trackers.json) B (tracker-1 listed)"

step "probe"
ldst-probe --list --timeout-ms 3000 >/tmp/t/probe.txt 2>/tmp/t/probe.err || die "ldst-probe --list: $(cat /tmp/t/probe.err)"
grep -q '^ldst-probe: /etc/ldst/host.env: set .*CYCLONEDDS_URI' /tmp/t/probe.err || die "ldst-probe did not read /etc/ldst/host.env: $(cat /tmp/t/probe.err)"
for kind in sensor-ingest positioning calibration gateway; do
  grep -q " kind=${kind} .*state=running alive=yes" /tmp/t/probe.txt || die "ldst-probe (host.env) does not see ${kind}: $(cat /tmp/t/probe.txt)"
done
echo "figure: ldst-probe --list with /etc/ldst/host.env: $(wc -l </tmp/t/probe.txt) processes: $(awk '{ print $2 }' /tmp/t/probe.txt | sort | tr '\n' ' ')"
ldst-probe --host-env "" --kind sensor-ingest --tracker tracker-1 --timeout-ms 3000 >/tmp/t/probe-default.txt ||
  die "ldst-probe with no settings (the installed loopback default) does not see the ingest"
echo "figure: ldst-probe --host-env '' (default config): $(cat /tmp/t/probe-default.txt)"

step "calibration (ldstctl runs create --wait)"
started=$(now)
ctl runs create --tracker tracker-1 --model paper --collect 30 --collect-timeout 60s --wait \
  --deadline 90s --format json >/tmp/t/run.json 2>/tmp/t/run.log || die "ldstctl runs create: $(cat /tmp/t/run.log)"
calibration=$(sed -n 's/.*"calibration": *"\([^"]*\)".*/\1/p' /tmp/t/run.json | head -n 1)
[ -n "${calibration}" ] || die "the run has no calibration: $(cat /tmp/t/run.json)"
echo "figure: calibration run: $(since "${started}") s, calibration ${calibration}"
ctl calibrations get "${calibration}" >/tmp/t/calibration.txt || die "ldstctl calibrations get ${calibration}"
sed 's/^/  /' /tmp/t/calibration.txt
awk '$NF == "yes" { printf "figure: calibration: %s = %s deg (sigma %s deg)\n", $1, $4, $5 }
     /^observability:/ { print "figure: calibration: " $0 }' /tmp/t/calibration.txt

step "stop"
for name in "${!pids[@]}"; do kill -TERM "${pids[${name}]}" 2>/dev/null || true; done
for name in "${!pids[@]}"; do
  code=0
  wait "${pids[${name}]}" || code=$?
  [ "${code}" = 0 ] || die "${name} exited ${code} on SIGTERM"
done
echo "figure: every service stopped with exit 0"

step "purge"
cd /
systemctl enable ldst-gateway.service ldst-ingest@tracker-1.service >/tmp/t/enable.log 2>&1 || die "systemctl enable: $(cat /tmp/t/enable.log)"
[ -L /etc/systemd/system/multi-user.target.wants/ldst-gateway.service ] || die "systemctl enable made no link"
[ -L /etc/systemd/system/multi-user.target.wants/ldst-ingest@tracker-1.service ] || die "systemctl enable made no instance link"
DEBIAN_FRONTEND=noninteractive apt-get purge -y ldst >/tmp/t/purge.log 2>&1 || die "apt-get purge: $(tail -n 20 /tmp/t/purge.log)"
left=$(find /etc/systemd /var/lib/systemd/deb-systemd-helper-enabled /var/lib/systemd/deb-systemd-helper-masked \
  -name 'ldst-*' 2>/dev/null || true)
[ -z "${left}" ] || die "units' state left after purge: ${left}"
[ ! -e /var/lib/ldst ] || die "/var/lib/ldst left after purge"
[ ! -e /etc/ldst ] || die "/etc/ldst left after purge: $(ls -A /etc/ldst)"
getent passwd ldst >/dev/null || die "purge deleted the user ldst (it must be locked, not deleted)"
passwd -S ldst | awk '{ exit !($2 == "L") }' || die "the user ldst is not locked: $(passwd -S ldst)"
expires=$(getent shadow ldst | cut -d: -f8)
[ -n "${expires}" ] && [ "${expires}" -le 1 ] || die "the user ldst is not expired (shadow expire field '${expires}')"
echo "figure: purge: no ldst-* unit link or state left, /var/lib/ldst and /etc/ldst gone, user ldst locked ($(passwd -S ldst | cut -d' ' -f2)) and expired (day ${expires})"
echo "PASS"
INSIDE
grep '^figure:' "${run_log}" | sed 's/^figure: /[ldst] check-package: /' >&2 || true
if ((rc != 0)) || ! grep -qx PASS "${run_log}"; then
  cat "${run_log}" >&2
  fail "the installed package's check in the container (exit ${rc}; log ${run_log})"
fi
ldst_log "check-package: all checks passed (log ${run_log})"
