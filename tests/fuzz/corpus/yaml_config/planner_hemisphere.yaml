planner:
  hemisphere:
    center_height: 0.05
