planner:
  smoothed_normals:
    m: 12
    epsilon: 0.014999999999999999
    max_tries: 50
