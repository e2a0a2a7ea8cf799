experiment:
  trials: 3
  area_levels: []
  thresholds: {tau_area: 0.02, tau_sigma: 0.3}
