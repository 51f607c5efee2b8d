planner:
  ? {x: 1}
  : 2
