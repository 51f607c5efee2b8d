planner:
  centre_of_mass:
    enabled: false
    depth_jump: 0.01
    scale_x: 0.02
    scale_y: 0.05
    scale_z: 0.03
    min_points: 30
