planner:
  gripper:
    max_opening: 0.085000000000000006
    min_opening: 0
    finger_width: 0.021999999999999999
    finger_thickness: 0.01
    finger_length: 0.044999999999999998
    palm_width: 0.125
    palm_depth: 0.040000000000000001
    palm_height: 0.059999999999999998
    max_force: 60
    pregrasp_distance: 0.10000000000000001
