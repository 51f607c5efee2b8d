planner:
  collision:
    enabled: true
    clearance: 0.003
    table_band: 0.005
    table_tolerance: 0.005
    opening_margin: 0.01
    unknown_space: free
    shadow_margin: 0.01
    min_points: 1
    candidate_factor: 4
    fuse_frames: true
