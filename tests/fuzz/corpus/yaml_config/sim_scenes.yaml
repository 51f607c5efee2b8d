sim:
  scenes:
    light_objects: 10
    dense_objects: 20
    light_radius: 0.13
    dense_radius: 0.1
    drop_height: 0.05
    drop_interval: 0.15
    settle_speed: 0.01
    max_settle_time: 3
    fast_settle: true
