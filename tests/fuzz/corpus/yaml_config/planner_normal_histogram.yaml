planner:
  normal_histogram:
    m: 12
    theta_bins: 16
    phi_bin_width: 0.06283185307179587
