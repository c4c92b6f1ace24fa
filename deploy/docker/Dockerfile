# syntax=docker/dockerfile:1
# One image for every lds-tracker service (ldst-ingest, -positioning, -calibration, -gateway,
# ldstctl, ldst-probe), built from the repository root:
#   docker build -f deploy/docker/Dockerfile -t ldst:latest .
#   podman build -f deploy/docker/Dockerfile -t ldst:latest .
# Stage 1 builds with Debian 12's -dev packages and makes the Debian package (cpack, as
# deploy/check-deploy.sh does; prefix /usr); stage 2 installs that package on a bare Debian 12:
# its Depends (from dpkg-shlibdeps, and libjs-leaflet for the web page) bring exactly the shared
# libraries, and its postinst the system user ldst, which the container runs as (never root;
# the compose file also drops every capability and mounts the root read-only).
# Built on CI by deploy/check-containers.sh (stage `containers`, podman 4.3 with a base image
# made by deploy/containers/engine.sh); deploy/README.md ("Containers") has its build times.

FROM debian:12 AS build
ARG DEBIAN_FRONTEND=noninteractive
# What CMake needs for the targets the package holds (services, tools; no test, no benchmark):
# GTest is found by the top-level CMakeLists.txt even when no suite is built.
RUN apt-get update \
 && apt-get install -y --no-install-recommends \
      cmake g++ ninja-build ccache pkg-config dpkg-dev fakeroot file \
      cyclonedds-dev cyclonedds-tools \
      libprotobuf-dev protobuf-compiler libgrpc++-dev protobuf-compiler-grpc \
      libeigen3-dev libgeographiclib-dev proj-data \
      libgtest-dev libgmock-dev libsqlite3-dev libfmt-dev libcli11-dev libssl-dev \
      libcpp-httplib-dev \
 && rm -rf /var/lib/apt/lists/*
WORKDIR /src
COPY . .
# The layers from here on change with every source change: the label lets a CI machine remove
# them when they are left untagged (deploy/check-containers.sh), keeping the packages' layer.
LABEL org.lds-tracker.per-source=true
# Prefix /usr, as the package installs. No test suite, no fuzz replay, no benchmark: only the
# services and tools that cpack packs. The compile goes through ccache in a build cache mount
# (BuildKit and buildah keep it between builds on one machine; it is never in the image): a
# rebuild after a source change recompiles only what changed (CCACHE_BASEDIR: paths under /src
# are hashed relative). Installed, the binaries find their data relative to /usr/bin
# (common/service/installed_data.hpp): the web page in /usr/share/ldst/web and, when
# CYCLONEDDS_URI is unset, the loopback config in /usr/share/ldst/cyclonedds.
RUN --mount=type=cache,target=/root/.cache/ccache \
    export CCACHE_DIR=/root/.cache/ccache CCACHE_BASEDIR=/src \
 && cmake -S . -B /build -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_INSTALL_PREFIX=/usr \
      -DLDST_SUITES= -DLDST_SKIP_SUITES=fuzz -DLDST_BENCHMARKS=OFF \
 && ccache --zero-stats >/dev/null \
 && cmake --build /build --parallel 2 \
 && ccache --show-stats \
 && cd /build && cpack -G DEB

FROM debian:12-slim AS runtime
ARG DEBIAN_FRONTEND=noninteractive
LABEL org.lds-tracker.per-source=true
COPY --from=build /build/ldst_*_amd64.deb /tmp/
RUN apt-get update \
 && apt-get install -y --no-install-recommends /tmp/ldst_*_amd64.deb \
 && rm -rf /var/lib/apt/lists/* /tmp/ldst_*_amd64.deb
# The compose file mounts its configs under /etc/ldst/compose and the stores under /var/lib/ldst.
USER ldst
WORKDIR /var/lib/ldst
# No CYCLONEDDS_URI: the installed loopback config is the default; the compose file sets each
# host's own.
CMD ["ldst-gateway", "--help"]
