#!/usr/bin/env bash
# Installs the Debian 12 packages lds-tracker needs to build, test and run.
# Idempotent and unattended: when every package is present it changes nothing.
set -euo pipefail

# shellcheck source=deploy/env.sh
source "$(dirname "${BASH_SOURCE[0]}")/env.sh"

packages=(
  # toolchain
  cmake g++ ninja-build ccache pkg-config
  # middleware: Cyclone DDS (C library, idlc, ddsperf), protobuf, gRPC
  cyclonedds-dev cyclonedds-tools
  libprotobuf-dev protobuf-compiler libgrpc++-dev protobuf-compiler-grpc
  # numerics and geodesy
  libeigen3-dev libgeographiclib-dev geographiclib-tools proj-data
  # tests and benchmarks
  libgtest-dev libgmock-dev libbenchmark-dev
  # storage
  libsqlite3-dev
  # messages with numbers (fmt) and command-line parsing (CLI11, header-only)
  libfmt-dev libcli11-dev
  # Python gRPC clients (Debian's /usr/bin/python3)
  python3 python3-grpcio python3-grpc-tools
  # network namespaces for integration tests
  iproute2
  # the gateway's web view: HTTP server (cpp-httplib), Leaflet for the page; its browser test
  # (e2e_web_view): headless chromium through chromedriver and selenium
  libcpp-httplib-dev libjs-leaflet chromium chromium-driver python3-selenium
  # the gateway's bearer-token digests (libssl-dev); the test PKIs of
  # deploy/security/make-grpc-certs.sh and make-pki.sh (openssl; the DDS Security
  # plugins come with libddsc0debian)
  libssl-dev openssl
  # the gateway's /metrics under a real Prometheus (e2e_metrics_prometheus: the server; the
  # example rules of deploy/prometheus checked by deploy_prometheus_rules: promtool)
  prometheus
  # the .clang-format check of deploy/test.sh
  clang-format
  # the fuzz stage of deploy/test.sh (deploy/fuzz.sh): clang with libFuzzer and its sanitizers
  clang libclang-rt-14-dev
  # deploy/check-package.sh: the Debian package (cpack: dpkg-shlibdeps, fakeroot; systemd for the
  # units' checks); the container engine and docker-compose of check-package.sh and
  # check-containers.sh come from deploy/containers/engine.sh
  dpkg-dev fakeroot file systemd
)

is_installed() {
  [[ "$(dpkg-query -W -f='${db:Status-Abbrev}' "$1" 2>/dev/null)" == ii* ]]
}

missing=()
for pkg in "${packages[@]}"; do
  is_installed "${pkg}" || missing+=("${pkg}")
done

if ((${#missing[@]} == 0)); then
  ldst_log "install-deps: all ${#packages[@]} packages already installed; nothing to do"
  exit 0
fi

ldst_log "install-deps: missing ${#missing[@]} of ${#packages[@]}: ${missing[*]}"

as_root=()
if ((EUID != 0)); then
  if command -v sudo >/dev/null 2>&1; then
    as_root=(sudo -n --preserve-env=DEBIAN_FRONTEND)
  else
    ldst_log "install-deps: not root and no sudo; install these by hand: ${missing[*]}"
    exit 1
  fi
fi

apt_opts=(-o DPkg::Lock::Timeout=300 -o Dpkg::Options::=--force-confdef -o Dpkg::Options::=--force-confold)
apt_log="$(mktemp -t ldst-apt.XXXXXX.log)"
run_apt() {
  if ! "${as_root[@]}" apt-get "${apt_opts[@]}" "$@" >>"${apt_log}" 2>&1; then
    ldst_log "install-deps: 'apt-get $*' failed; its output:"
    cat "${apt_log}" >&2
    exit 1
  fi
}
run_apt update
run_apt install -y --no-install-recommends "${missing[@]}"
rm -f "${apt_log}"

still_missing=()
for pkg in "${missing[@]}"; do
  is_installed "${pkg}" || still_missing+=("${pkg}")
done
if ((${#still_missing[@]} > 0)); then
  ldst_log "install-deps: failed to install: ${still_missing[*]}"
  exit 1
fi

ldst_log "install-deps: installed ${#missing[@]} package(s):"
for pkg in "${missing[@]}"; do
  printf '  %s %s\n' "${pkg}" "$(dpkg-query -W -f='${Version}' "${pkg}")" >&2
done
