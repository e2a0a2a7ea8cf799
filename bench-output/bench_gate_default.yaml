node:
  name: bench-gate
  domain: 142
  transport: default
  interfaces: [127.0.0.1]
  duration_s: 0
  gate:
    namespaces: [bench]
    status_period_s: 0.5
    stale_timeout_s: 10
    isolation: auto
