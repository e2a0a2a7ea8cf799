# The paper's full gate with bounded blend: what `confgate replay` runs with
# no config. Copy and edit; `confgate plugins describe NAME` lists parameters.
gate:
  proxies: [area, stability]      # evaluated in this order; [] = always execute
  area:
    plugin: confgate/AreaProxy
    tau_area: 0.025583            # fraction of image area
  stability:
    plugin: confgate/StabilityProxy
    window: 5                     # frames
    tau_sigma: 0.256323           # deg
  hold_policy:
    plugin: confgate/BoundedBlendHold
    alpha: 0.1
    rho: 0.3
    max_hold: 15                  # frames
