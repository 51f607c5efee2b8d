# Example gadsd configuration (gadsd --config FILE). Every key is optional;
# missing keys keep their built-in defaults (`gadsd --print-config` prints
# them all). Unknown keys and out-of-range values stop gadsd with a message
# naming the key.

planner:                 # the planner (docs/configuration.md)
  method: gads           # gads, cem-random, smoothed-normals, normal-histogram, random, top-down
  k: 10                  # top-k mean for direction quality
  seed: 0                # same seed + same frame = same plan
  num_workers: 0         # planner worker threads (0: all hardware threads)
  top_n: 5               # distinct grasps per plan
  gripper:               # your gripper's dimensions [m]
    max_opening: 0.085
    finger_length: 0.045

daemon:
  # LCM bus. ttl=0 keeps traffic on this host; use ttl=1 to reach a robot
  # controller on the LAN. recv_buf_size avoids losing large frames
  # (raise net.core.rmem_max to match).
  lcm_url: "udpm://239.255.76.67:7667?ttl=0&recv_buf_size=4194304"
  depth_channel: GADS_DEPTH   # frames arrive on <prefix>GADS_DEPTH
  plan_channel: GADS_PLAN     # answers go to <prefix>GADS_PLAN
  status_channel: GADS_STATUS # heartbeat
  heartbeat_period: 1.0       # [s]
  planning_threads: 1         # frames planned at once (each uses the worker pool)
  max_robots: 16              # robots that may have a frame waiting
  max_frame_bytes: 67108864   # largest pixel payload accepted [bytes]
  max_width: 8192             # [px]
  max_height: 8192            # [px]
  session_capacity: 256       # overview plans remembered for their second sight
  session_timeout: 60.0       # [s] ... and for how long (after the plan or its last use)
  shutdown_grace: 0.5         # [s] a plan in flight may still take at SIGTERM
  latency_window: 1000        # answers behind the heartbeat's latency figures
  log_level: info             # trace, debug, info, warn, error, off
