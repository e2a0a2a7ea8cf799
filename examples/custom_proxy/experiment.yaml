# The paper's protocol on the embedded default data, with the example's
# proxy and policy beside the built-ins. `confgate eval --config` this file
# with the example's build directory on CONFGATE_PLUGIN_PATH.
experiment:
  trials: 5
  proxies:
    area: {plugin: confgate/AreaProxy}
    stability: {plugin: confgate/StabilityProxy, window: 5}
    jump: {plugin: example/CentroidJumpProxy}   # max_jump left free: calibrated
  gates:
    - {id: always, proxies: []}
    - {id: full, proxies: [area, stability]}
    - {id: full_jump, proxies: [area, stability, jump], debounce_frames: 3}
  # The paper's two thresholds are calibrated on `full` as the paper does,
  # then max_jump on `full_jump` with those two fixed (calibration.mode
  # staged, the default; mode: joint sweeps all three on one gate).
  policies:
    - {id: freeze, plugin: confgate/FreezeHold}
    - {id: blend, plugin: confgate/BoundedBlendHold}
    - {id: slew, plugin: example/SlewLimitHold, max_rate_deg_s: 45}
