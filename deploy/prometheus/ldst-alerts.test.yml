# promtool test rules ldst-alerts.test.yml: each alert of ldst-alerts.yml fires on a series
# that should fire it, and stays quiet on one that should not.
rule_files:
  - ldst-alerts.yml
evaluation_interval: 15s
tests:
  - interval: 15s
    input_series:
      - series: 'ldst_process_state{kind="calibration",process_id="calibration@h/1",state="degraded"}'
        values: '0 1x20'
      - series: 'ldst_process_state{kind="calibration",process_id="calibration@h/1",state="stopping"}'
        values: '0x20'
      - series: 'ldst_process_heartbeat_timestamp_seconds{kind="calibration",process_id="calibration@h/1"}'
        # heartbeats until 60 s, then none
        values: '0 15 30 45 60 60 60 60 60 60 60 60 60 60 60 60 60 60 60 60 60'
      - series: 'ldst_gateway_position_gaps_total'
        values: '0 0 0 1 1 1 1 1 1 1 1 1 1 1 1 1 1 1 1 1 1'
      - series: 'ldst_gateway_tracker_last_seen_timestamp_seconds{tracker="tracker-1"}'
        values: '0 15 30 45 60 60 60 60 60 60 60 60 60 60 60 60 60 60 60 60 60'
      - series: 'ldst_gateway_web_access_unauthenticated_total{instance="a"}'
        values: '0+5x20'
      - series: 'ldst_gateway_web_access_unauthenticated_total{instance="b"}'
        values: '0+1x20'
      - series: 'ldst_gateway_web_access_denied_total{instance="a"}'
        values: '0x20'
      - series: 'ldst_gateway_access_denied_total{instance="a"}'
        values: '0 0 1 1 1 1 1 1 1 1 1 1 1 1 1 1 1 1 1 1 1'
      - series: 'ldst_gateway_access_unauthenticated_total{instance="a"}'
        values: '0x20'
      - series: 'up{job="ldst-gateway",instance="127.0.0.1:8080"}'
        values: '1x20'
    alert_rule_test:
      - eval_time: 4m
        alertname: LdstCalibrationDegraded
        exp_alerts:
          - exp_labels: {severity: warning, kind: calibration, process_id: "calibration@h/1", state: degraded}
            exp_annotations: {summary: "Calibration service calibration@h/1 degraded"}
      - eval_time: 1m
        alertname: LdstCalibrationDegraded
        exp_alerts: []
      - eval_time: 2m
        alertname: LdstPositionGaps
        exp_alerts:
          - exp_labels: {severity: warning}
            exp_annotations: {summary: "1 new position gap record(s) in 10 min"}
      - eval_time: 4m
        alertname: LdstTrackerSilent
        exp_alerts:
          - exp_labels: {severity: warning, tracker: tracker-1}
            exp_annotations: {summary: "Tracker tracker-1 silent for 3m 0s"}
      - eval_time: 4m
        alertname: LdstProcessSilent
        exp_alerts:
          - exp_labels: {severity: warning, kind: calibration, process_id: "calibration@h/1"}
            exp_annotations: {summary: "calibration calibration@h/1 sent no heartbeat for 3m 0s"}
      - eval_time: 4m
        alertname: LdstAccessDenials
        exp_alerts:
          - exp_labels: {severity: warning}
            exp_annotations: {summary: "97 refused API/web requests in 5 min"}
      - eval_time: 4m
        alertname: LdstGatewayScrapeFailing
        exp_alerts: []
