# Planner config for the PrimeSense frames in shared/data/real-depth: a
# workspace box in the table frame T (x along the image's x, y toward the top
# of the image, z up) that keeps the robot's own gripper fingers (bottom of
# the image, 14 cm above the table) and the table's far edge out of the
# object points. They are still re-projected into every view, so grasps avoid
# them. Use: gads plan --config deploy/primesense.yaml ...
scene:
  table:
    workspace:
      min: [-0.24, -0.145, -0.01]
      max: [0.24, 0.22, 0.30]
