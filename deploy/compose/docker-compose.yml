# lds-tracker as a network of hosts, in containers (deploy/README.md, "Containers"):
#   tracker-a, tracker-b   one "tracker host" each: ldst-ingest (a simulated tracker, its own place
#                          and errors: scenarios/) and ldst-positioning sharing its network
#   central                ldst-gateway (gRPC on the host's 127.0.0.1:50051 only) and
#                          ldst-calibration sharing its network; stores in named volumes
#   demo                   one shot: calibrates both trackers through the API, prints before/after
# Discovery is unicast (deploy/cyclonedds/tracker.xml, central.xml): no multicast on the bridge.
#   docker build -f deploy/docker/Dockerfile -t ldst:latest .   (from the repository root)
#   docker-compose -f deploy/compose/docker-compose.yml up
# Checked in CI with `docker-compose config` only: no container engine runs there.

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

x-tracker-env: &tracker-env
  CYCLONEDDS_URI: file:///usr/share/ldst/cyclonedds/tracker.xml
  LDST_INTERFACE: eth0
  LDST_CENTRAL: central
  LDST_MAX_PARTICIPANTS: "9"
  LDST_SITE: ""

services:
  central:
    <<: *ldst
    hostname: central
    # Plaintext on the container network needs --insecure (the gateway refuses a non-loopback
    # address without TLS otherwise): the port is published on the host's 127.0.0.1 only, and
    # the demo container on the bridge is the only other client. Field use: TLS (README,
    # Security: gRPC).
    command: ["ldst-gateway", "--config", "/usr/share/ldst/config/gateway.json", "--domain", "0",
              "--listen", "0.0.0.0:50051", "--db", "/var/lib/ldst/gateway.db", "--insecure"]
    environment:
      CYCLONEDDS_URI: file:///usr/share/ldst/cyclonedds/central.xml
      LDST_INTERFACE: eth0
      LDST_ADDRESS: central
      LDST_MAX_PARTICIPANTS: "9"
      LDST_SITE: ""
    volumes:
      - ./config:/etc/ldst/compose/config:ro
      - gateway-store:/var/lib/ldst
    ports:
      - "127.0.0.1:50051:50051"
    networks:
      ldst:
        ipv4_address: 10.231.50.10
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
    environment:
      CYCLONEDDS_URI: file:///usr/share/ldst/cyclonedds/central.xml
      LDST_INTERFACE: eth0
      LDST_ADDRESS: central
      LDST_MAX_PARTICIPANTS: "9"
      LDST_SITE: ""
    volumes:
      - calibration-store:/var/lib/ldst
    depends_on:
      central:
        condition: service_healthy
    healthcheck:
      test: ["CMD", "ldst-probe", "--kind", "calibration", "--timeout-ms", "4000"]
      interval: 10s
      timeout: 6s
      retries: 6

  tracker-a:
    <<: *ldst
    hostname: tracker-a
    command: ["ldst-ingest", "--config", "/etc/ldst/compose/config/ingest-tracker-a.json",
              "--domain", "0"]
    environment:
      <<: *tracker-env
      LDST_ADDRESS: tracker-a
    networks:
      ldst:
        ipv4_address: 10.231.50.11
    depends_on:
      central:
        condition: service_healthy
    healthcheck:
      test: ["CMD", "ldst-probe", "--kind", "sensor-ingest", "--tracker", "tracker-a",
             "--timeout-ms", "4000"]
      interval: 10s
      timeout: 6s
      retries: 6

  tracker-a-positioning:
    <<: *ldst
    network_mode: "service:tracker-a"
    command: ["ldst-positioning", "--config", "/usr/share/ldst/config/positioning.json",
              "--domain", "0"]
    environment:
      <<: *tracker-env
      LDST_ADDRESS: tracker-a
    depends_on:
      tracker-a:
        condition: service_healthy
    healthcheck:
      test: ["CMD", "ldst-probe", "--kind", "positioning", "--timeout-ms", "4000"]
      interval: 10s
      timeout: 6s
      retries: 6

  tracker-b:
    <<: *ldst
    hostname: tracker-b
    command: ["ldst-ingest", "--config", "/etc/ldst/compose/config/ingest-tracker-b.json",
              "--domain", "0"]
    environment:
      <<: *tracker-env
      LDST_ADDRESS: tracker-b
    networks:
      ldst:
        ipv4_address: 10.231.50.12
    depends_on:
      central:
        condition: service_healthy
    healthcheck:
      test: ["CMD", "ldst-probe", "--kind", "sensor-ingest", "--tracker", "tracker-b",
             "--timeout-ms", "4000"]
      interval: 10s
      timeout: 6s
      retries: 6

  tracker-b-positioning:
    <<: *ldst
    network_mode: "service:tracker-b"
    command: ["ldst-positioning", "--config", "/usr/share/ldst/config/positioning.json",
              "--domain", "0"]
    environment:
      <<: *tracker-env
      LDST_ADDRESS: tracker-b
    depends_on:
      tracker-b:
        condition: service_healthy
    healthcheck:
      test: ["CMD", "ldst-probe", "--kind", "positioning", "--timeout-ms", "4000"]
      interval: 10s
      timeout: 6s
      retries: 6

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
    ipam:
      config:
        - subnet: 10.231.50.0/24

volumes:
  gateway-store:
  calibration-store:
