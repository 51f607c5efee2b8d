planner:
  random_cem:
    m: 24
    c: 12
    r: 2
    n: 3
    p: 0.25
    regularization: 0.002
    em_iterations: 30
