# The paper's full gate plus the example centroid-jump proxy.
gate:
  proxies: [area, stability, jump]
  area:
    plugin: confgate/AreaProxy
    tau_area: 0.025583
  stability:
    plugin: confgate/StabilityProxy
    window: 5
    tau_sigma: 0.256323
  jump:
    plugin: example/CentroidJumpProxy
    max_jump: 0.01
  hold_policy:
    plugin: confgate/BoundedBlendHold
    alpha: 0.1
    rho: 0.3
    max_hold: 15
