sim:
  camera:
    width: 320
    height: 240
    fx: 191.5
    fy: 191.5
    cx: 159.5
    cy: 119.5
    z_near: 0.05
    z_far: 4
    min_depth: 0.1
    max_depth: 3
    p_GC: [0, 0, -0.12]
