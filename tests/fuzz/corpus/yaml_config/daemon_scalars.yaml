daemon:
  lcm_url: udpm://239.255.76.67:7667?ttl=0
  depth_channel: GADS_DEPTH
  plan_channel: GADS_PLAN
  status_channel: GADS_STATUS
  heartbeat_period: 1
  planning_threads: 1
  max_robots: 16
  max_frame_bytes: 67108864
  max_width: 8192
  max_height: 8192
  session_capacity: 256
  session_timeout: 60
  shutdown_grace: 0.5
  latency_window: 1000
  log_level: info
