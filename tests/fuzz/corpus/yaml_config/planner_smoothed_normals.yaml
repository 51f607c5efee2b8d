planner:
  smoothed_normals:
    m: 12
    epsilon: 0.015
    max_tries: 50
