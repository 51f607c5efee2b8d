"""Checks the generated Python bindings of the gads LCM messages (encode and
decode only: Debian ships no Python LCM runtime). Called by
python_bindings_test with: <python package dir> <plan.bin in> <frame.bin out>.
Encodes a 4 x 3 float32 depth_frame_t for the C++ side to decode, and prints
fields of a plan_t that the C++ side encoded."""
import struct
import sys

sys.path.insert(0, sys.argv[1])
import gads  # noqa: E402

with open(sys.argv[2], "rb") as f:
    plan = gads.plan_t.decode(f.read())
print("plan status=%d method=%s k=%d grasps=%d directions=%d width=%.3f robot=%s"
      % (plan.status, plan.method, plan.k, plan.num_grasps, plan.num_directions,
         plan.grasp.width, plan.robot))
print("alternatives=%d first_quality=%.2f"
      % (plan.num_alternatives, plan.alternatives[0].grasp.quality))

frame = gads.depth_frame_t()
frame.utime = 1
frame.request_id = 4242
frame.robot = "py"
frame.camera = "python"
frame.stage = gads.depth_frame_t.STAGE_OVERVIEW
frame.width, frame.height = 4, 3
frame.fx, frame.fy, frame.cx, frame.cy = 50.0, 51.0, 1.5, 1.0
frame.pose_known = True
frame.X_WC.position = [0.1, 0.2, 0.6]
frame.X_WC.quaternion_wxyz = [0.0, 1.0, 0.0, 0.0]
frame.encoding = gads.depth_frame_t.ENCODING_FLOAT32
frame.depth_scale = 1.0
frame.byte_order = gads.depth_frame_t.BYTE_ORDER_LITTLE_ENDIAN
frame.compression = gads.depth_frame_t.COMPRESSION_NONE
frame.data = struct.pack("<12f", *[0.5 + 0.01 * i for i in range(12)])
frame.data_size = len(frame.data)
frame.method = "top-down"
frame.k = 3
frame.seed_set = True
frame.seed = -1
frame.mask = bytes([0, 0, 0, 0, 0, 1, 1, 0, 0, 0, 0, 0])  # the middle two pixels: the target
frame.mask_size = len(frame.mask)
with open(sys.argv[3], "wb") as f:
    f.write(frame.encode())
print("frame written")
