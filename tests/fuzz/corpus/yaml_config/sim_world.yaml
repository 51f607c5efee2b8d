sim:
  world:
    timestep: 0.002
    integrator: implicit
    cone: elliptic
    impratio: 10
    solver_iterations: 50
    solver_tolerance: 9.9999999999999995e-07
    noslip_iterations: 0
    multiccd: true
    table_size: [1.2, 1]
    table_friction: 0.59999999999999998
    finger_friction: 1
    drop_zone_x: 2
    finger_coupling: true
    finger_kp: 5000
    finger_damping: 40
    pad_rows: 3
    pad_columns: 2
    pad_thickness: 0.0030000000000000001
    pad_timeconst: 0.0040000000000000001
    pad_priority: 1
