# The simulator's physics before the grasp-physics work (docs/simulation.md,
# "Physics settings"): pyramidal cones, impratio 1, Euler, 4 ms steps, two
# independent finger actuators, one box per finger, fixed 0.35 s closing.
# For old-versus-new comparisons on the same scenes:
#   gads-bench --config deploy/sim-legacy-physics.yaml --seed 0 ...
sim:
  world:
    timestep: 0.004
    integrator: Euler
    cone: pyramidal
    impratio: 1
    solver_iterations: 30
    solver_tolerance: 1.0e-6
    noslip_iterations: 0
    multiccd: false
    finger_coupling: false
    pad_rows: 1
    pad_columns: 1
    pad_thickness: 0.010
    pad_timeconst: 0.01
    pad_priority: 0
  scenes:
    fast_settle: false
  attempt:
    close_time: 0.35
    close_min_time: 0.35
