# syntax=docker/dockerfile:1
# One image for every lds-tracker service (ldst-ingest, -positioning, -calibration, -gateway,
# ldstctl, ldst-probe), built from the repository root:
#   docker build -f deploy/docker/Dockerfile -t ldst:latest .
# Stage 1 builds with Debian 12's -dev packages and makes the Debian package (cpack, like
# deploy/check-deploy.sh); stage 2 installs that package on a bare Debian 12: its Depends (from
# dpkg-shlibdeps) bring exactly the shared libraries, and its postinst the system user ldst,
# which the container runs as (never root; the compose file also drops every capability and
# mounts the root read-only). Not built on the project's CI machines (no container engine
# there): deploy/README.md says what was and was not run.

FROM debian:12 AS build
ARG DEBIAN_FRONTEND=noninteractive
RUN apt-get update \
 && apt-get install -y --no-install-recommends \
      cmake g++ ninja-build pkg-config dpkg-dev fakeroot file \
      cyclonedds-dev cyclonedds-tools \
      libprotobuf-dev protobuf-compiler libgrpc++-dev protobuf-compiler-grpc \
      libeigen3-dev libgeographiclib-dev proj-data \
      libgtest-dev libgmock-dev libsqlite3-dev libfmt-dev libcli11-dev libssl-dev \
 && rm -rf /var/lib/apt/lists/*
WORKDIR /src
COPY . .
# The binaries fall back to the installed loopback config when CYCLONEDDS_URI is unset.
RUN cmake -S . -B /build -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DLDST_BENCHMARKS=OFF \
      -DLDST_DEFAULT_CYCLONEDDS_URI=file:///usr/share/ldst/cyclonedds/loopback.xml \
 && cmake --build /build --parallel 2 --target \
      ldst-ingest ldst-positioning ldst-calibration ldst-gateway ldstctl ldst ldst-probe \
 && cd /build && cpack -G DEB

FROM debian:12-slim AS runtime
ARG DEBIAN_FRONTEND=noninteractive
COPY --from=build /build/ldst_*_amd64.deb /tmp/
RUN apt-get update \
 && apt-get install -y --no-install-recommends /tmp/ldst_*_amd64.deb \
 && rm -rf /var/lib/apt/lists/* /tmp/ldst_*_amd64.deb
# The compose file mounts its configs under /etc/ldst/compose and the stores under /var/lib/ldst.
USER ldst
WORKDIR /var/lib/ldst
ENV CYCLONEDDS_URI=file:///usr/share/ldst/cyclonedds/loopback.xml
CMD ["ldst-gateway", "--help"]
