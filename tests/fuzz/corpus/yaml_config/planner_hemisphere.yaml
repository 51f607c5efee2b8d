planner:
  hemisphere:
    center_height: 0.050000000000000003
