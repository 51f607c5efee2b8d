# Planner config for the PrimeSense frames in shared/data/real-depth. The
# robot's own gripper fingers stand in the bottom of those images, 14 cm above
# the table, 0.54-0.70 m from the camera: a self mask (a box in the camera
# frame C: x right, y down, z forward) keeps them out of the object points.
# They are still re-projected into every view, so grasps avoid them. The
# table's extent, its warped far edge and the sensor's mixed pixels need no
# configuration (docs/real-cameras.md).
# Use: gads plan --config deploy/primesense.yaml ...
scene:
  self_mask:
    min: [-1.0, 0.15, 0.0]
    max: [1.0, 1.0, 0.70]
