# Parameter profile `real`: the paper's real-robot column (DESIGN.md §4) over `sim`.
profile: real
base: sim

map:
  ray_range_m: 3.5             # ρ_max (paper)

camera:
  detection_range_m: 3.5       # d_max (paper)

robot:
  speed_mps: 0.8               # u (paper)
  turn_rate_radps: 0.5         # ω (paper)

semantic:
  standoffs_m: [1.2, 1.8, 2.4] # D (paper)

vlm:
  max_keep: 5                  # candidates kept per verdict (paper)

ground_truth:
  sweep_spacing_m: 1.0         # ours: finer for the small rooms of the real profile
