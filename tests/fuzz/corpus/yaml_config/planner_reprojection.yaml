planner:
  reprojection:
    width: 256
    height: 256
    hole_fill_radius: 2
    fill_with_table: false
    input_stride: 0
