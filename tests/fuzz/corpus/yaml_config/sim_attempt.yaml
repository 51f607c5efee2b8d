sim:
  attempt:
    view_height: 0.55000000000000004
    approach_speed: 0.25
    approach_force: 20
    opening_margin: 0.01
    close_time: 0.34999999999999998
    close_min_time: 0.10000000000000001
    lift_height: 0.20000000000000001
    lift_speed: 0.40000000000000002
    hold_time: 0.25
    success_height: 0.10000000000000001
    settle_time: 0.40000000000000002
    second_sight: true
