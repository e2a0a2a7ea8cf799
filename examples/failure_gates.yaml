# Gates made for the failures of real perception, against always-execute +
# filter baselines, on the embedded default data:
#   confgate eval --config examples/failure_gates.yaml --out results/
# The report's "Failure models" table gives, per failure model and rate, the
# best gated composition beside the best baseline. The innovation proxy
# tracks the heading with a turn-rate Kalman filter and fails a prediction
# that jumps away from the track (an outlier burst, a 180 deg flip); area and
# stability keep the thresholds the paper's protocol calibrates on this data.
experiment:
  proxies:
    area: {plugin: confgate/AreaProxy, tau_area: 0.0003027979417322802}
    stability: {plugin: confgate/StabilityProxy, window: 5, tau_sigma: 0.7433271941530054}
    innovation: {plugin: confgate/InnovationProxy, measurement_std_deg: 0.5, max_nis: 6.635}
  gates:
    - {id: always, proxies: []}
    - {id: full, proxies: [area, stability]}
    - {id: innovation, proxies: [innovation]}
    - {id: innovation_debounce3, proxies: [innovation], debounce_frames: 3}
    - {id: full_innovation, proxies: [area, stability, innovation]}
  perturbations:
    - {kind: outlier_burst, levels: [0.05, 0.2, 1.0], mean_frames: 5}
    - {kind: flip, levels: [0.05, 0.2, 1.0], mean_frames: 8}
    - {kind: dropout, levels: [0.05, 0.2, 1.0], mean_frames: 15}
    - {kind: occlusion, levels: [0.05, 0.2, 1.0], mean_frames: 15}
  centroid_levels: [0.01]
  area_levels: []
  baseline_reference: freeze
  closed_loop: {trials: 100}      # 20 s each: short bursts are rare events per trial
