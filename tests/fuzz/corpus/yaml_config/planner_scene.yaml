planner:
  scene:
    range:
      z_min: 0.10000000000000001
      z_max: 5
    table:
      ransac_distance: 0.0060000000000000001
      ransac_iterations: 500
      min_table_fraction: 0.10000000000000001
      max_table_tilt: 1.3999999999999999
      object_margin: 0.0050000000000000001
      max_object_height: 0.5
      min_object_points: 30
      workspace: ~
      seed: 1
    normals:
      max_depth_change_factor: 0.0050000000000000001
      smoothing_size: 10
