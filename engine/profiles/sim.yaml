# Parameter profile `sim`: the paper's simulation column (DESIGN.md §4, POSE Table "Summary
# of Key Parameters") and our choices where the paper gives none (marked "ours"; reasons in
# docs/usage.md "Parameters"). Every key is defined here exactly once; real.yaml overrides
# some. methods::buildProfile builds every module's Options from these keys and refuses a
# profile with a key it does not use. Override any of them with `pose sim --params FILE`
# (same shape, only the keys to change). Units are in the names; angles in degrees.
profile: sim

map:
  resolution_m: 0.1            # voxel size (ours: the usual choice for this class of planner)
  ray_range_m: 8.0             # ρ_max: scans are inserted and every ray query walks up to here

lidar:                          # the mapping LiDAR: 360° × ±22.5° (paper)
  fov_deg: 45.0                # vertical field of view; the posture band's half width is half of it
  channels: 32                 # ours: 32 × 512 keeps a 1200 s mission > 50× real time (docs/benchmarks.md)
  columns: 512
  scan_rate_hz: 1.0            # ours
  range_noise_std_m: 0.02      # ours: OS-1-class range noise, drawn from the seed

camera:
  panorama_width_px: 1024      # ours: S_min is measured in these pixels
  panorama_height_px: 512
  period_s: 3.0                # ours: camera frames while moving (every posture takes one too)
  detection_range_m: 6.0       # d_max (paper)

robot:                          # Spot
  speed_mps: 1.2               # u (paper)
  turn_rate_radps: 0.6         # ω (paper)
  pitch_max_deg: 30            # θ_max (paper: the limit of the pitch grid)
  roll_max_deg: 20             # φ_max
  pitch_rate_dps: 30           # ours: body posture change rates
  roll_rate_dps: 30
  posture_hold_s: 1.0          # ours: dwell per posture observation
  body_height_m: 0.52          # ours, from Spot's published dimensions
  lidar_mount_m: [0.0, 0.0, 0.18]
  camera_mount_m: [0.15, 0.0, 0.28]
  footprint_length_m: 1.1
  footprint_width_m: 0.5

semantic:
  sectors: 8                   # N_s (paper)
  standoffs_m: [3.0, 4.0, 5.0] # D (paper)
  min_score_px2: 1000          # S_min (paper)
  box_inflation_m: 0.5         # δ_b (paper)

posture:
  pitches_deg: [-30, -15, 0, 15, 30]  # Θ (paper)
  rolls_deg: [-20, 0, 20]             # Φ (paper)
  yaw_step_deg: 5              # δψ of eq. (7) (ours)
  gain_tolerance: 0.0          # ε (ours, beyond the paper): aim-aligned execution may take any posture
                               # with G >= (1 - ε) G* that is quicker to execute; 0 = the paper's rule
  lattice_columns: 1024        # ours: eq. (4)'s ray lattice, an OS-1-64's resolution over the fov
  lattice_channels: 64

exploration:
  gamma: 0.5                   # γ of eq. (9) (ours)

vlm:                            # Algorithm 1's sessions
  max_keep: 3                  # candidates kept per verdict (paper)
  consult_period_s: 10         # T_c (ours)
  ttl_s: 60                    # T_ttl (ours)
  heartbeat_period_s: 10       # ours
  drift_tolerance_m: 0.5       # ours: centroid drift that invalidates a verdict
  idle_periods: 3              # n (ours)
  regrow_fraction: 0.25        # ours: object growth that re-consults
  skip_unchanged_consults: 1   # ours (#18): 1 = a consult whose inputs match the verdict's is not sent
  input_tolerance: 0.1         # ours: tint change / relative reach change that counts as changed

mission:                        # the experiment (paper Sec. V-B, DESIGN.md §6)
  time_limit_s: 1200
  coverage_goal: 0.90          # C_s threshold of the termination rule
  plateau_window_s: 30
  plateau_growth: 0.001        # 0.1 percentage points
  sample_period_s: 1.0         # metrics time series step
  start_jitter_m: 0.5          # ours: the seed moves the start up to this far (the suite uses 2)

ground_truth:                   # the reference sweep that defines the observable volume V
  sweep_spacing_m: 2.0         # ours: grid of collision-free level poses
  sweep_channels: 32           # the mission LiDAR's default geometry
  sweep_columns: 512
  oracle_spacing_m: 0.25       # ours: reachable base positions of the observability oracle (S_o,res)
  flood_cell_m: 0.05           # ours: cells of the exterior flood fill (half the map voxel)
