#!/usr/bin/env bash
# deploy/check-deploy.sh [BUILD_DIR]: the deployment artefacts, checked the way CI can.
#
#   1. the Debian package: cpack in BUILD_DIR (already built: nothing is recompiled), its
#      control data (conffiles, maintainer scripts, dependencies from dpkg-shlibdeps);
#   2. installed on this machine with `apt-get install ./ldst_<ver>_amd64.deb`: the system user
#      ldst, /var/lib/ldst, /etc/ldst; `ldst-gateway --help` run from /usr/bin;
#   3. the installed systemd units accepted by `systemd-analyze verify`;
#   4. the package purged again if it was not installed before (trap: also on failure).
# (The compose file is not read here: deploy/check-containers.sh, stage `containers`, runs it.)
# Exit 0 when every check passed, 1 otherwise.
set -euo pipefail

# shellcheck source=deploy/env.sh
source "$(dirname "${BASH_SOURCE[0]}")/env.sh"
cd "${LDST_REPO_ROOT}"

build_dir="${1:-build}"
[[ "${build_dir}" == /* ]] || build_dir="${LDST_REPO_ROOT}/${build_dir}"
apt_opts=(-o DPkg::Lock::Timeout=300 -o Dpkg::Options::=--force-confnew)

fail() {
  ldst_log "check-deploy: FAILED: $*"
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
ldst_log "check-deploy: built $(basename "${deb}") ($(du -h "${deb}" | cut -f1))"
dpkg-deb --info "${deb}" >"${build_dir}/deb-info.txt"
dpkg-deb --contents "${deb}" >"${build_dir}/deb-contents.txt"
depends="$(dpkg-deb --field "${deb}" Depends)"
ldst_log "check-deploy: Depends: ${depends}"
for lib in libddsc0debian libgrpc++ libprotobuf libsqlite3 libgeographiclib; do
  [[ "${depends}" == *"${lib}"* ]] || fail "Depends lacks ${lib} (dpkg-shlibdeps)"
done
conffiles="$(dpkg-deb --ctrl-tarfile "${deb}" | tar -xO ./conffiles)"
for f in host.env gateway.json calibration.json positioning.json ingest-tracker-1.json; do
  grep -qx "/etc/ldst/${f}" <<<"${conffiles}" || fail "conffiles lacks /etc/ldst/${f}"
done
for f in ./usr/bin/ldst-gateway ./usr/bin/ldst-probe ./usr/lib/systemd/system/ldst-ingest@.service \
  ./usr/lib/systemd/system/ldst-.service.d/10-ldst.conf ./usr/share/ldst/cyclonedds/tracker.xml \
  ./etc/ldst/host.env ./usr/share/ldst/web/index.html; do
  grep -q " ${f}\$" "${build_dir}/deb-contents.txt" || fail "the package lacks ${f}"
done

# ---- 2. installed with apt ----------------------------------------------------------------
was_installed=0
[[ "$(dpkg-query -W -f='${db:Status-Abbrev}' ldst 2>/dev/null)" == ii* ]] && was_installed=1
as_root=()
((EUID == 0)) || as_root=(sudo -n)
cleanup() {
  if ((was_installed == 0)); then
    "${as_root[@]}" apt-get "${apt_opts[@]}" purge -y ldst >/dev/null 2>&1 || true
  fi
}
trap cleanup EXIT
apt_log="${build_dir}/apt-install.log"
"${as_root[@]}" apt-get "${apt_opts[@]}" install -y --no-install-recommends "${deb}" >"${apt_log}" 2>&1 || {
  tail -n 30 "${apt_log}" >&2
  fail "apt-get install ${deb} (log ${apt_log})"
}
[[ "$(dpkg-query -W -f='${Version}' ldst)" == "$(dpkg-deb --field "${deb}" Version)" ]] || fail "dpkg does not list the new ldst"
getent passwd ldst >/dev/null || fail "postinst made no user ldst"
[[ "$(stat -c %U /var/lib/ldst)" == ldst ]] || fail "/var/lib/ldst is not owned by ldst"
[[ -f /etc/ldst/host.env ]] || fail "/etc/ldst/host.env missing"
/usr/bin/ldst-gateway --help >"${build_dir}/installed-gateway-help.txt" || fail "/usr/bin/ldst-gateway --help exited $?"
grep -q "listen" "${build_dir}/installed-gateway-help.txt" || fail "/usr/bin/ldst-gateway --help printed no usage"
for program in ldst-ingest ldst-positioning ldst-calibration ldstctl ldst-probe; do
  "/usr/bin/${program}" --help >/dev/null || fail "/usr/bin/${program} --help exited $?"
done
ldst_log "check-deploy: installed; /usr/bin/ldst-gateway --help ok; user ldst, /var/lib/ldst, /etc/ldst present"

# ---- 3. systemd units ---------------------------------------------------------------------
units=(/usr/lib/systemd/system/ldst-gateway.service /usr/lib/systemd/system/ldst-calibration.service
       /usr/lib/systemd/system/ldst-positioning.service)
verify_log="${build_dir}/systemd-verify.log"
# A template is verified through an instance; ldst-ingest@tracker-1 reads the shipped
# /etc/ldst/ingest-tracker-1.json.
ln -sf /usr/lib/systemd/system/ldst-ingest@.service "${build_dir}/ldst-ingest@tracker-1.service"
if ! SYSTEMD_LOG_LEVEL=notice systemd-analyze verify --man=no "${units[@]}" \
  "${build_dir}/ldst-ingest@tracker-1.service" >"${verify_log}" 2>&1 || [[ -s "${verify_log}" ]]; then
  cat "${verify_log}" >&2
  fail "systemd-analyze verify"
fi
ldst_log "check-deploy: systemd-analyze verify: ${#units[@]} units + ldst-ingest@tracker-1 clean"

ldst_log "check-deploy: all checks passed"
