planner:
  method: gads
  k: 10
  seed: 0
  num_workers: 0
  top_n: 5
  min_grasp_separation: 0.02
  min_quality: 0.050000000000000003
  phi_max: 0.44879895051282759
  selection_view_scale: 1
  direction_score: entries
