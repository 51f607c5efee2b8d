sim:
  world:
    timestep: 0.002
    integrator: implicit
    cone: elliptic
    impratio: 10
    solver_iterations: 50
    solver_tolerance: 1e-06
    noslip_iterations: 0
    multiccd: true
    table_size: [1.2, 1]
    table_friction: 0.6
    finger_friction: 1
    drop_zone_x: 2
    finger_coupling: true
    finger_kp: 5000
    finger_damping: 40
    pad_rows: 3
    pad_columns: 2
    pad_thickness: 0.003
    pad_timeconst: 0.004
    pad_priority: 1
    bin:
      enabled: false
      outer_size: [0.36, 0.36]
      wall_height: 0.08
      wall_thickness: 0.01
      floor_thickness: 0.01
