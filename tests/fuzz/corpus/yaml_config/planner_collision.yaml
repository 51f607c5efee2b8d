planner:
  collision:
    enabled: true
    clearance: 0.0030000000000000001
    table_band: 0.0050000000000000001
    table_tolerance: 0.0050000000000000001
    opening_margin: 0.01
    unknown_space: free
    shadow_margin: 0.01
    min_points: 1
    candidate_factor: 4
