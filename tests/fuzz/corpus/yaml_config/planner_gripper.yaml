planner:
  gripper:
    max_opening: 0.085
    min_opening: 0
    finger_width: 0.022
    finger_thickness: 0.01
    finger_length: 0.045
    palm_width: 0.125
    palm_depth: 0.04
    palm_height: 0.06
    max_force: 60
    pregrasp_distance: 0.1
