planner:
  scene:
    camera: ""
    range:
      z_min: 0.1
      z_max: 5
    working_pixels: 307200
    filter:
      mixed_pixels: true
      max_incidence: 1.48
      noise_at_1m: 0.0015
      min_speckle_pixels: 40
    self_mask: ~
    table:
      ransac_distance: 0.006
      ransac_iterations: 500
      min_table_fraction: 0.1
      max_table_tilt: 1.4
      object_margin: 0.005
      max_object_height: 0.5
      min_object_points: 30
      workspace: ~
      seed: 1
      surface_slope: 0.35
      within_extent: true
      min_cluster_points: 30
      world_z_up: true
      max_world_tilt: 0.5236
    normals:
      max_depth_change_factor: 0.005
      smoothing_size: 10
    containers:
      enabled: true
      depth_jump: 0.01
      min_area: 0.05
      rim_width: 0.02
      min_wall_height: 0.02
      min_rim_coverage: 0.6
      min_points: 200
      walls_without_floor: true
      thin_rim: true
      max_wall_thickness: 0.02
      min_wall_length: 0.1
