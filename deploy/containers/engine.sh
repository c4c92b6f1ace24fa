#!/usr/bin/env bash
# deploy/containers/engine.sh: a real container engine on this Debian 12 machine, for the CI
# stages `containers` and `package` (deploy/test.sh) and for a user who wants to run the compose
# network without Docker. Idempotent: what is already in place is kept (the base image too, so a
# second run on the same machine takes seconds).
#
#   1. packages: podman (Debian 4.3), runc, the CNI plugins with dnsname (containers on one
#      network find each other by name), catatonit (the init of `init: true` containers),
#      debootstrap, docker-compose (1.29, against podman's Docker-compatible API; Debian's
#      podman-compose 1.0.3 crashes on `ipv4_address`);
#   2. /etc/containers/containers.conf when there is none: runtime runc (crun refuses the
#      v1/hybrid cgroups of such hosts) and default_ulimits nofile 1024, nproc 4096 (a host
#      that does not permit raising a limit refuses podman's default of raising them);
#   3. the base images docker.io/library/debian:12 and :12-slim, when podman has none: no
#      registry is needed: `debootstrap --variant=minbase bookworm` from this host's own Debian
#      mirror (/etc/apt/sources.list.d/debian.sources, copied into the image so that apt inside
#      a container reaches the same mirror), `podman import`ed and tagged;
#   4. podman's Docker API on unix:///run/podman/podman.sock (podman system service), started
#      in the background when nothing answers there.
# Prints `engine: ready (...)` and exits 0, or says what failed and exits 1.
#   usage: deploy/containers/engine.sh            (as root)
#   after it: export DOCKER_HOST=unix:///run/podman/podman.sock
set -euo pipefail

# shellcheck source=deploy/env.sh
source "$(dirname "${BASH_SOURCE[0]}")/../env.sh"

fail() {
  ldst_log "engine: FAILED: $*"
  exit 1
}
((EUID == 0)) || fail "run as root (podman's rootful engine, debootstrap)"

# ---- 1. packages ----------------------------------------------------------------------------
packages=(podman runc containernetworking-plugins golang-github-containernetworking-plugin-dnsname
  catatonit debootstrap docker-compose iptables curl)
missing=()
for pkg in "${packages[@]}"; do
  [[ "$(dpkg-query -W -f='${db:Status-Abbrev}' "${pkg}" 2>/dev/null)" == ii* ]] || missing+=("${pkg}")
done
if ((${#missing[@]} > 0)); then
  ldst_log "engine: installing ${missing[*]}"
  apt_log="$(mktemp -t ldst-engine-apt.XXXXXX.log)"
  if ! { apt-get -o DPkg::Lock::Timeout=300 update &&
    DEBIAN_FRONTEND=noninteractive apt-get -o DPkg::Lock::Timeout=300 install -y \
      --no-install-recommends "${missing[@]}"; } >"${apt_log}" 2>&1; then
    tail -n 40 "${apt_log}" >&2
    fail "apt-get install ${missing[*]} (log ${apt_log})"
  fi
  rm -f "${apt_log}"
fi

# ---- 2. containers.conf ---------------------------------------------------------------------
conf=/etc/containers/containers.conf
if [[ ! -f "${conf}" ]]; then
  mkdir -p /etc/containers
  cat >"${conf}" <<'CONF'
# Written by lds-tracker's deploy/containers/engine.sh (only when this file did not exist).
[containers]
# Raising a limit is not permitted on some hosts (setrlimit: Operation not permitted): start
# every container with these instead of podman's defaults.
default_ulimits = ["nofile=1024:1024", "nproc=4096:4096"]

[engine]
# crun refuses v1/hybrid cgroups ("cgroups in hybrid mode not supported").
runtime = "runc"
CONF
  ldst_log "engine: wrote ${conf} (runtime runc, default_ulimits)"
fi
runtime="$(podman info --format '{{.Host.OCIRuntime.Name}}' 2>/dev/null)" || fail "podman info: $(podman info 2>&1 | tail -n 3)"

# ---- 3. the base images ---------------------------------------------------------------------
base=docker.io/library/debian:12
if ! podman image exists "${base}"; then
  sources=/etc/apt/sources.list.d/debian.sources
  [[ -f "${sources}" ]] || fail "${sources} missing: the base image is made from this host's mirror"
  mirror="$(awk '/^URIs:/ { print $2; exit }' "${sources}")"
  [[ -n "${mirror}" ]] || fail "no URIs: line in ${sources}"
  rootfs="$(mktemp -d -t ldst-rootfs.XXXXXX)"
  trap 'rm -rf "${rootfs}"' EXIT
  ldst_log "engine: debootstrap --variant=minbase bookworm from ${mirror} (a few minutes, once)"
  debootstrap_log="$(mktemp -t ldst-debootstrap.XXXXXX.log)"
  debootstrap --variant=minbase bookworm "${rootfs}" "${mirror}" >"${debootstrap_log}" 2>&1 || {
    tail -n 30 "${debootstrap_log}" >&2
    fail "debootstrap (log ${debootstrap_log})"
  }
  rm -f "${rootfs}/etc/apt/sources.list"
  cp "${sources}" "${rootfs}/etc/apt/sources.list.d/debian.sources"
  # As Debian's own images: no apt caches, no recommends.
  rm -rf "${rootfs}"/var/cache/apt/archives/*.deb "${rootfs}"/var/lib/apt/lists/*
  printf 'APT::Install-Recommends "false";\n' >"${rootfs}/etc/apt/apt.conf.d/90ldst-no-recommends"
  tar -C "${rootfs}" -c . | podman import --quiet --change 'CMD ["bash"]' - localhost/debian:12 >/dev/null ||
    fail "podman import"
  rm -rf "${rootfs}" "${debootstrap_log}"
  trap - EXIT
  podman tag localhost/debian:12 "${base}" docker.io/library/debian:12-slim || fail "podman tag"
  ldst_log "engine: base image ${base} (and :12-slim) made from ${mirror}"
fi
podman image exists docker.io/library/debian:12-slim || podman tag "${base}" docker.io/library/debian:12-slim

# ---- 4. the Docker API ----------------------------------------------------------------------
socket=/run/podman/podman.sock
api_up() { curl -sf --unix-socket "${socket}" http://d/_ping >/dev/null 2>&1; }
if ! api_up; then
  mkdir -p /run/podman
  rm -f "${socket}"
  # --time=0: never exits on its own; setsid: not in this script's process group, so it outlives
  # the CI stage that started it (later stages and runs on this machine reuse it).
  setsid podman system service --time=0 "unix://${socket}" >/run/podman/service.log 2>&1 </dev/null &
  for _ in $(seq 100); do
    api_up && break
    sleep 0.1
  done
  api_up || fail "podman system service did not answer on ${socket} ($(tail -n 5 /run/podman/service.log))"
  ldst_log "engine: started podman system service on unix://${socket}"
fi
ldst_log "engine: ready (podman $(podman version --format '{{.Client.Version}}'), runtime ${runtime}, base ${base}, DOCKER_HOST=unix://${socket})"
