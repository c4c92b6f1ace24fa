# Example Prometheus scrape configuration for lds-tracker (deploy/README.md "Monitoring").
# Prometheus scrapes the gateway's web view at /metrics: HTTPS when the gateway has tls files
# (then ca_file is the CA that signed its certificate), plain HTTP only on loopback. /metrics
# needs the role viewer (access_policy.hpp, rule "Metrics"): give Prometheus a viewer's token in
# a file readable by Prometheus only (a line "<token> prometheus viewer" in the gateway's tokens
# file). Checked by the test deploy_prometheus_rules (promtool check config).
global:
  scrape_interval: 15s
  evaluation_interval: 15s

rule_files:
  - ldst-alerts.yml

scrape_configs:
  - job_name: ldst-gateway
    metrics_path: /metrics
    scheme: https
    tls_config:
      ca_file: /etc/ldst/tls/ca.crt
    authorization:
      type: Bearer
      credentials_file: /etc/prometheus/ldst-viewer.token
    static_configs:
      - targets: ["gateway.example.internal:8443"]
