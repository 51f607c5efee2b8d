planner:
  model:
    layout:
      num_angles: 16
      num_depths: 16
      stride: 4
    friction: 0.5
    collision_margin: 0.003
    min_insertion: 0.01
    width_margin: 0.01
    centre_row_contact: false
