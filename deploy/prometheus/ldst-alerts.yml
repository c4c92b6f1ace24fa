# Example Prometheus alerting rules for lds-tracker, on the metrics the gateway serves at
# /metrics (services/gateway/README.md "The web view", deploy/README.md "Monitoring"). Checked by the test
# deploy_prometheus_rules (promtool check rules, promtool test rules ldst-alerts.test.yml) and
# loaded by a real Prometheus in e2e_metrics_prometheus. Thresholds are examples: tune them to
# the site (a tracker that only works by day is "silent" every night).
groups:
  - name: ldst
    rules:
      - alert: LdstGatewayScrapeFailing
        expr: up{job="ldst-gateway"} == 0
        for: 1m
        labels: {severity: critical}
        annotations:
          summary: "Prometheus cannot scrape the ldst gateway at {{ $labels.instance }}"
          description: "Down, or refusing the scrape (401/403: check the viewer token file)."

      - alert: LdstTrackerSilent
        # The gateway heard nothing of the tracker (observation, position, status, calibration)
        # for 30 s.
        expr: time() - ldst_gateway_tracker_last_seen_timestamp_seconds > 30
        for: 1m
        labels: {severity: warning}
        annotations:
          summary: "Tracker {{ $labels.tracker }} silent for {{ $value | humanizeDuration }}"

      - alert: LdstProcessSilent
        # A process sends ProcessStatus every second; one that stopped cleanly said "stopping".
        expr: >
          (time() - ldst_process_heartbeat_timestamp_seconds > 10)
          and on (process_id) ldst_process_state{state="stopping"} == 0
        for: 30s
        labels: {severity: warning}
        annotations:
          summary: "{{ $labels.kind }} {{ $labels.process_id }} sent no heartbeat for {{ $value | humanizeDuration }}"

      - alert: LdstCalibrationDegraded
        # The calibration service reports degraded while its last operation failed.
        expr: ldst_process_state{kind="calibration", state="degraded"} == 1
        for: 2m
        labels: {severity: warning}
        annotations:
          summary: "Calibration service {{ $labels.process_id }} degraded"

      - alert: LdstProcessDegraded
        expr: ldst_process_state{kind!="calibration", state="degraded"} == 1
        for: 2m
        labels: {severity: warning}
        annotations:
          summary: "{{ $labels.kind }} {{ $labels.process_id }} (tracker {{ $labels.tracker }}) degraded"

      - alert: LdstPositionGaps
        # Positions published but never stored (gateway down past the replay window, store
        # queue overflow): ListPositionGaps names them.
        expr: increase(ldst_gateway_position_gaps_total[10m]) > 0
        labels: {severity: warning}
        annotations:
          summary: "{{ $value }} new position gap record(s) in 10 min"

      - alert: LdstStoreDroppingPositions
        expr: increase(ldst_gateway_positions_store_dropped_total[5m]) > 0
        labels: {severity: critical}
        annotations:
          summary: "The gateway's store queue is full: positions dropped"

      - alert: LdstAccessDenials
        # Refused gRPC calls and web requests (no/unknown token, role too low). The four
        # counters are on /metrics from the start (0), so the sum exists. (One selector over
        # the four names does not work: increase() drops the name and the series collide.)
        expr: >
          sum(increase(ldst_gateway_access_denied_total[5m]))
          + sum(increase(ldst_gateway_access_unauthenticated_total[5m]))
          + sum(increase(ldst_gateway_web_access_denied_total[5m]))
          + sum(increase(ldst_gateway_web_access_unauthenticated_total[5m]))
          > 20
        labels: {severity: warning}
        annotations:
          summary: "{{ $value }} refused API/web requests in 5 min"
