planner:
  alternatives:
    count: 2
    min_separation: 0.35
    replace_failed_choice: true
