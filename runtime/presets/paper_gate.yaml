# The paper's gate: the full gate (box area, then the stability of the last
# k predictions) and bounded blend on HOLD, each with its plugin's defaults
# (the paper's thresholds tau_area 0.025583 and tau_sigma 0.256323, k = 5;
# alpha 0.1, rho 0.3, max_hold 15). `confgate replay` and a gate node use it
# when no gate config is given, and it fills what a gate config leaves out.
gate:
  proxies: [area, stability]
  area:
    plugin: confgate/AreaProxy
  stability:
    plugin: confgate/StabilityProxy
  hold_policy:
    plugin: confgate/BoundedBlendHold
  debounce_frames: 1
