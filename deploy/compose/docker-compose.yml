# lds-tracker as a network of hosts, in containers (deploy/README.md, "Containers"). Each "host"
# is a network namespace held by a container that only waits (`central`, `tracker-a`,
# `tracker-b`: `sleep infinity` under an init, never restarted by anything); every process is
# its own container joining one of them (network_mode: service:HOST), so a process that crashes
# is restarted (restart: on-failure) into the same namespace, at the same address, and the
# others see it again. (Were a process itself the namespace's owner, the processes sharing it
# would lose their network when it restarts: docker/compose#6626.)
#   tracker-a, tracker-b   a tracker host each: -ingest (a simulated tracker, its own place and
#                          errors: scenarios/) and -positioning
#   central                -gateway (gRPC; published on the host's 127.0.0.1:50051 by default)
#                          and -calibration; stores in named volumes
#   demo                   one shot: calibrates both trackers through the API, prints before/after
# Discovery is unicast (deploy/cyclonedds/tracker.xml, central.xml): no multicast on the bridge.
# Cyclone's peers are the hosts' fixed addresses, ${LDST_NET}.10/.11/.12: podman disables name
# resolution on an internal network, and Cyclone resolves a peer's name only once at start-up.
# Settings (environment, or an .env file beside this one):
#   LDST_NET            first three octets of the bridge's /24 (default 10.231.50)
#   LDST_NET_INTERNAL   true: the bridge has no route out (deploy/check-containers.sh; default false)
#   LDST_GRPC_PUBLISH   where the host publishes the gateway's port 50051 (default 127.0.0.1:50051;
#                       `127.0.0.1:` picks a free port)
#   docker build -f deploy/docker/Dockerfile -t ldst:latest .   (from the repository root)
#   docker-compose -f deploy/compose/docker-compose.yml up -d
# Run in CI by deploy/check-containers.sh (stage `containers` of deploy/test.sh) with podman 4.3
# and docker-compose 1.29: image build, all healthy, demo, a killed positioning back, down/up.

x-ldst: &ldst
  image: ldst:latest
  build:
    context: ../..
    dockerfile: deploy/docker/Dockerfile
  init: true
  restart: on-failure
  read_only: true
  cap_drop: [ALL]
  security_opt: ["no-new-privileges:true"]
  tmpfs: [/tmp]
  volumes:
    - ./config:/etc/ldst/compose/config:ro
    - ./scenarios:/etc/ldst/compose/scenarios:ro
    - ./demo.sh:/etc/ldst/compose/demo.sh:ro

# A host: holds the network namespace (address, published port) for its processes.
x-host: &host
  <<: *ldst
  restart: "no"
  command: ["sleep", "infinity"]
  volumes: []

x-tracker-env: &tracker-env
  CYCLONEDDS_URI: file:///usr/share/ldst/cyclonedds/tracker.xml
  LDST_INTERFACE: eth0
  LDST_CENTRAL: ${LDST_NET:-10.231.50}.10
  LDST_MAX_PARTICIPANTS: "9"
  LDST_SITE: ""

x-central-env: &central-env
  CYCLONEDDS_URI: file:///usr/share/ldst/cyclonedds/central.xml
  LDST_INTERFACE: eth0
  LDST_ADDRESS: ${LDST_NET:-10.231.50}.10
  LDST_MAX_PARTICIPANTS: "9"
  LDST_SITE: ""

x-probe: &probe
  interval: 10s
  timeout: 6s
  retries: 6

services:
  central:
    <<: *host
    hostname: central
    ports:
      - "${LDST_GRPC_PUBLISH:-127.0.0.1:50051}:50051"
    networks:
      ldst:
        ipv4_address: ${LDST_NET:-10.231.50}.10

  central-gateway:
    <<: *ldst
    network_mode: "service:central"
    # Plaintext on the container network needs --insecure (the gateway refuses a non-loopback
    # address without TLS otherwise): the port is published on the host's 127.0.0.1 only, and
    # the demo container in the same namespace is the only other client. Field use: TLS
    # (docs/security.md, gRPC).
    command: ["ldst-gateway", "--config", "/usr/share/ldst/config/gateway.json", "--domain", "0",
              "--listen", "0.0.0.0:50051", "--db", "/var/lib/ldst/gateway.db", "--insecure"]
    environment: *central-env
    volumes:
      - ./config:/etc/ldst/compose/config:ro
      - gateway-store:/var/lib/ldst
    healthcheck:
      test: ["CMD", "ldstctl", "health", "check", "--server", "127.0.0.1:50051", "--deadline", "3s"]
      interval: 5s
      timeout: 4s
      retries: 12
      start_period: 5s

  central-calibration:
    <<: *ldst
    network_mode: "service:central"
    command: ["ldst-calibration", "--config", "/usr/share/ldst/config/calibration.json",
              "--domain", "0", "--db", "/var/lib/ldst/calibration.db"]
    environment: *central-env
    volumes:
      - calibration-store:/var/lib/ldst
    depends_on:
      central-gateway:
        condition: service_healthy
    healthcheck:
      <<: *probe
      test: ["CMD", "ldst-probe", "--kind", "calibration", "--timeout-ms", "4000"]

  tracker-a:
    <<: *host
    hostname: tracker-a
    networks:
      ldst:
        ipv4_address: ${LDST_NET:-10.231.50}.11

  tracker-a-ingest:
    <<: *ldst
    network_mode: "service:tracker-a"
    command: ["ldst-ingest", "--config", "/etc/ldst/compose/config/ingest-tracker-a.json",
              "--domain", "0"]
    environment:
      <<: *tracker-env
      LDST_ADDRESS: ${LDST_NET:-10.231.50}.11
    depends_on:
      central-gateway:
        condition: service_healthy
    healthcheck:
      <<: *probe
      test: ["CMD", "ldst-probe", "--kind", "sensor-ingest", "--tracker", "tracker-a",
             "--timeout-ms", "4000"]

  tracker-a-positioning:
    <<: *ldst
    network_mode: "service:tracker-a"
    # --state-file: restart marks, so a restarted positioning positions its outage's
    # observations from the replay window, once (docs/reliability.md "Positioning restart").
    command: ["ldst-positioning", "--config", "/usr/share/ldst/config/positioning.json",
              "--domain", "0", "--state-file", "/var/lib/ldst/positioning.marks"]
    volumes:
      - tracker-a-positioning-state:/var/lib/ldst
    environment:
      <<: *tracker-env
      LDST_ADDRESS: ${LDST_NET:-10.231.50}.11
    depends_on:
      tracker-a-ingest:
        condition: service_healthy
    healthcheck:
      <<: *probe
      test: ["CMD", "ldst-probe", "--kind", "positioning", "--timeout-ms", "4000"]

  tracker-b:
    <<: *host
    hostname: tracker-b
    networks:
      ldst:
        ipv4_address: ${LDST_NET:-10.231.50}.12

  tracker-b-ingest:
    <<: *ldst
    network_mode: "service:tracker-b"
    command: ["ldst-ingest", "--config", "/etc/ldst/compose/config/ingest-tracker-b.json",
              "--domain", "0"]
    environment:
      <<: *tracker-env
      LDST_ADDRESS: ${LDST_NET:-10.231.50}.12
    depends_on:
      central-gateway:
        condition: service_healthy
    healthcheck:
      <<: *probe
      test: ["CMD", "ldst-probe", "--kind", "sensor-ingest", "--tracker", "tracker-b",
             "--timeout-ms", "4000"]

  tracker-b-positioning:
    <<: *ldst
    network_mode: "service:tracker-b"
    # --state-file: restart marks, so a restarted positioning positions its outage's
    # observations from the replay window, once (docs/reliability.md "Positioning restart").
    command: ["ldst-positioning", "--config", "/usr/share/ldst/config/positioning.json",
              "--domain", "0", "--state-file", "/var/lib/ldst/positioning.marks"]
    volumes:
      - tracker-b-positioning-state:/var/lib/ldst
    environment:
      <<: *tracker-env
      LDST_ADDRESS: ${LDST_NET:-10.231.50}.12
    depends_on:
      tracker-b-ingest:
        condition: service_healthy
    healthcheck:
      <<: *probe
      test: ["CMD", "ldst-probe", "--kind", "positioning", "--timeout-ms", "4000"]

  demo:
    <<: *ldst
    restart: "no"
    network_mode: "service:central"
    command: ["bash", "/etc/ldst/compose/demo.sh", "127.0.0.1:50051"]
    depends_on:
      central-calibration:
        condition: service_healthy
      tracker-a-positioning:
        condition: service_healthy
      tracker-b-positioning:
        condition: service_healthy

networks:
  ldst:
    driver: bridge
    internal: ${LDST_NET_INTERNAL:-false}
    ipam:
      config:
        - subnet: ${LDST_NET:-10.231.50}.0/24

volumes:
  gateway-store:
  calibration-store:
  tracker-a-positioning-state:
  tracker-b-positioning-state:
