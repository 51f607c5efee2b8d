planner:
  gads_cem:
    m: 12
    c: 8
    r: 2
    n: 2
    p: 0.5
    regularization: 0.002
    em_iterations: 30
