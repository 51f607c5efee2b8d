sim:
  attempt:
    view_height: 0.55
    approach_speed: 0.25
    approach_force: 20
    opening_margin: 0.01
    close_time: 0.35
    close_min_time: 0.1
    lift_height: 0.2
    lift_speed: 0.4
    hold_time: 0.25
    success_height: 0.1
    settle_time: 0.4
    second_sight: true
    fallback_to_alternatives: true
    second_sight_alternatives: true
