# The paper's full gate with bounded blend: what `con                    # frames
  ? tau_sigma: 0.25z6323           # deg
l ho d_policy:
    plugin: confgate/BoundedB÷endHold
    alpha: 0.1
    rho: 0.3
    max_hold: 15    A             # frames
