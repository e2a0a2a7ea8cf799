# The paper's gates beside the plugins beyond it, on the embedded default
# data:  confgate eval --config examples/beyond_the_paper.yaml --out results/
# Area and stability keep the thresholds the paper's protocol calibrates on
# this data (confgate eval with the defaults); the score and innovation
# thresholds are calibrated here, on the gate that uses all four proxies.
experiment:
  proxies:
    area: {plugin: confgate/AreaProxy, tau_area: 0.0003027979417322802}
    stability: {plugin: confgate/StabilityProxy, window: 5, tau_sigma: 0.7433271941530054}
    score: {plugin: confgate/ScoreProxy}                  # min_score calibrated
    innovation: {plugin: confgate/InnovationProxy, measurement_std_deg: 0.5}   # max_nis calibrated
  gates:
    - {id: always, proxies: []}
    - {id: full, proxies: [area, stability]}
    - {id: full_debounce3, proxies: [area, stability], debounce_frames: 3}
    - {id: score, proxies: [score]}
    - {id: innovation, proxies: [innovation]}
    - {id: all, proxies: [area, stability, score, innovation]}
  calibration:
    gate: all
  policies:
    - {id: freeze, plugin: confgate/FreezeHold}
    - {id: blend, plugin: confgate/BoundedBlendHold}
    - {id: rate_limit, plugin: confgate/RateLimitHold, max_rate_deg_s: 90, hold: blend}
    - {id: low_pass, plugin: confgate/LowPassHold, time_constant_s: 0.1}
