planner:
  method: gads
  k: 10
  seed: 0
  num_workers: 0
  top_n: 5
  min_grasp_separation: 0.02
  min_quality: 0.05
  phi_max: 0.4487989505128276
  selection_view_scale: 1
  direction_score: entries
  quality_model: analytic
  model_file: ""
