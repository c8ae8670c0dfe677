# tgboa run profile reproducing the paper (and equal to the built-in default;
# tests/app/profile_test.cpp checks that). Every key, its range and unit are in
# docs/configuration.md (`tgboa params --markdown`).

camera:
  fx_px: 1000.0        # with fy below and d = 10 m, reproduces Tables 3-5
  fy_px: 979.59
  cx_px: auto          # image centre, W/2
  cy_px: auto          # image centre, H/2

vision:
  prefilter: none      # each pixel thresholded as it is (section 2.2); box3: a 3x3 mean first
  polarity: bright     # objects are white in the Otsu binary image (section 2.2)
  min_object_area_px: 0
  safety_margin_px: 0
  grid_rows: 4         # 4 x 4 cells: R1 (central 2 x 2) + R2..R13
  grid_cols: 4
  overlap_tolerance_px: 0   # free iff A = 0 (eq. 1)
  min_contrast_levels: 0    # paper: Otsu's split is always taken, even of a uniform scene
  uniform_object_level: 256 # with a contrast floor: a uniform frame this bright is all obstacle; 256 = never
  horizon: none             # one Otsu split of the whole frame (section 2.2); level: sky and ground apart

plan:
  distance_m: 10.0     # x_k of Tables 3-5
  goal_direction: [1.0, 0.0, 0.0]   # straight ahead, body FLU
  clearance_weight_rad: 0.05
  hysteresis_rad: 0.05
  waypoint_count: 5    # section 3.1: five points ...
  hold_s: 5.0          # ... each held 5 s, 25 s in all

reference:
  mode: steps          # section 3.1: each point P_c + (i/5) v held for plan.hold_s (smooth: minimum-jerk moves)
  move_s: 3.0          # smooth mode only: minimum-jerk move to each point, then hold for the rest of hold_s
  cruise_speed_m_s: 2.0  # cruise mode only: constant speed along the vector
  cruise_blend_s: 1.0    # cruise mode only: blend from the current velocity / to rest
  yaw_rad: 0.0         # psi_ref; the paper keeps yaw at 0

vehicle:               # Table 2 (F-450)
  mass_kg: 1.3
  arm_length_m: 0.233
  jx_kg_m2: 8.825e-3
  jy_kg_m2: 8.825e-3
  jz_kg_m2: 14.39e-3
  jr_kg_m2: 104.0e-6   # rotor inertia, gyroscopic term (11)
  gravity_m_s2: 9.81
  thrust_coeff_n_s2: 52.5e-6   # b: F_i = b w_i^2
  drag_coeff_n_m_s2: 1.15e-6   # c: yaw torque c (-w1^2 + w2^2 - w3^2 + w4^2)
  rotor_speed_min_rad_s: 0.0   # not in the paper; hover is 246 rad/s
  rotor_speed_max_rad_s: 400.0 # not in the paper; thrust/weight 2.6
  motor_time_constant_s: 0.0   # no motor lag, as in the paper
  attitude_kinematics: small_angle   # (12): Theta_dot = Omega (9 reduced to I); "full" integrates (9)

control:               # PI-like backstepping, sections 2.4.2-2.4.5; gains from poles -a, -b: k = a + b, k0 = a b
  z1: {k: 2.91, k0: 0.029}     # (17) poles -2.9, -0.01
  z2: {k: 9.0, k0: 8.0}        # (20) poles -8, -1
  x1: {k: 2.31, k0: 0.023}     # (24) poles -2.3, -0.01
  x2: {k: 4.5, k0: 2.0}        # (27) poles -4, -0.5
  theta1: {k: 17.0, k0: 16.0}  # (29) poles -16, -1
  theta2: {k: 62.0, k0: 120.0} # (32) poles -60, -2
  y1: {k: 2.31, k0: 0.023}     # (35) poles -2.3, -0.01
  y2: {k: 4.5, k0: 2.0}        # (38) poles -4, -0.5
  phi1: {k: 17.0, k0: 16.0}    # (40) poles -16, -1
  phi2: {k: 62.0, k0: 120.0}   # (43) poles -60, -2
  psi1: {k: 3.1, k0: 0.3}      # (46) poles -3, -0.1
  psi2: {k: 12.5, k0: 6.0}     # (49) poles -12, -0.5
  max_tilt_rad: 0.35           # limits below are not in the paper (docs/controller.md)
  max_angular_rate_rad_s: 3.0
  max_horizontal_speed_m_s: 2.5
  max_vertical_speed_m_s: 1.5
  min_thrust_ratio: 0.2        # u1 >= 0.2 m g: (27) and (38) divide by u1
  max_thrust_ratio: 2.0
  min_cosine: 0.5              # no division by |cos| < 0.5
  derivative_filter_s: 0.005   # filtered derivatives of the virtual controls
  integral_band_m: 0.05        # position integrators see e clipped to +/- 5 cm
  integral_band_m_s: 0.1       # velocity integrators see e clipped to +/- 0.1 m/s

simulation:
  step_s: 0.001                # 1 kHz control, RK4 at the same step
  substeps: 1
  wind_force_n: [0.0, 0.0, 0.0]
  model_mass_scale: 1.0        # simulated mass / controller's mass
  initial_position_m: [0.0, 0.0, 0.0]   # P_c
  settle_tolerance_m: 0.05     # "reached" = within 5 cm until the next waypoint

# Not in the paper: the real-time system around it (docs/ingest.md,
# docs/architecture.md).
ingest:
  codec: h264                 # the Raspberry Pi's usual stream; or jpeg
  bind_address: "0.0.0.0"
  h264_payload_type: 96
  jpeg_payload_type: 26
  udp_buffer_bytes: 4194304   # 4 MiB socket buffer
  udp_reuse_address: false
  rtp_gate: true              # drop non-RTP, foreign payload types and SSRCs before the jitter buffer
  jitter_latency_ms: 5        # GStreamer's default is 200 ms
  jitter_drop_on_latency: false
  jitter_do_lost: true
  wait_for_keyframe: true
  decoder_threads: 1          # slice threading only: frame threading holds frames back
  decoder_max_errors: -1
  output_corrupt: false
  ntp_capture_time: true      # RFC 6051 capture stamps, when the sender adds them
  ntp_extension_id: 1
  appsink_max_buffers: 2      # live: bounded, oldest dropped
  pull_timeout_ms: 20
  convert_fallback: true

pipeline:
  pool_frames: 8
  max_width_px: 1280
  max_height_px: 720
  control_rate_hz: 1000.0
  realtime_priority: 40       # SCHED_FIFO where permitted; 0 = normal scheduling
  lock_step_stage_nice: 10    # fast replay: the decoder's threads first
  lock_memory: true
  stale_timeout_ms: 100.0
  replan_confirm_frames: 2
  replan: blocked            # Figure 12: new trajectory only when the flown region is blocked
  better_dwell_s: 2.0        # replan better only: keep a free flown region at least this long
  escape_after_s: 0.0        # 0: hold for ever when nothing is free (paper); tgboa demo climbs after 2 s
  escape_climb_m: 1.5
  escape_backoff_m: 1.0
  min_altitude_m: 0.5        # flying to a goal (tgboa demo) only: no region whose vector ends below this
  final_approach_m: 4.0      # flying to a goal only: this near, fly straight to it when its region is free
  failsafe_timeout_ms: 1000.0  # live: link silent this long -> failsafe
  failsafe: hold               # hold (resume when plans return) or land
  land_speed_m_s: 0.5
  mailbox_capacity: 16
  telemetry_queue_capacity: 16384
  control_record_every: 10    # controller CSV at 100 Hz
  progress_period_s: 5.0

# Used by `tgboa demo` only (the closed-loop flight through a simulated world;
# docs/world.md, docs/demo.md). The demo starts from pipelines/demo.yaml's changes.
world:
  distance_m: 60.0            # goal f_B this far ahead of the start f_A (world x)
  corridor_width_m: 8.0
  corridor_height_m: 5.0      # no obstacle is taller: going over is always possible
  altitude_m: 1.5
  density_per_100m2: 2.0      # obstacles per 100 m^2 of corridor floor (60 x 8 m: 10 obstacles)
  pole_fraction: 0.4
  sphere_fraction: 0.2
  box_min_size_m: 0.4
  box_max_size_m: 2.0
  box_min_height_m: 1.0
  box_max_height_m: 4.0
  pole_min_radius_m: 0.1
  pole_max_radius_m: 0.4
  pole_min_height_m: 2.5
  pole_max_height_m: 5.0
  sphere_min_radius_m: 0.4
  sphere_max_radius_m: 1.2
  start_keepout_m: 4.0
  goal_keepout_m: 3.0

render:
  style: flat                 # the paper's look; natural: sky, ground, sun, sensor (docs/world.md)
  camera_mount: gimbal        # level whatever the roll and pitch
  sensing_range_m: 15.0       # only obstacles this near are drawn
  near_plane_m: 0.05
  background_level: 45
  background_noise: 12
  object_level: 205
  object_noise: 12

demo:
  drone_radius_m: 0.25        # F-450
  goal_radius_m: 1.0
  time_limit_s: 0.0           # 0: 3 x the straight-line time at cruise speed + 20 s
  fps_hz: 90.0
  video_every_frames: 3       # annotated camera video at 30 fps
  video_max_s: 60.0
