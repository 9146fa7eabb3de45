# Scripted inspection tour of factory_a (the `./pose.sh demo` mission): around each of the
# five targets, stop at viewpoints 3–4 m away, face the target and pitch the nose up
# (pitch -30°, the body limit) to bring the tops into the LiDAR band. Hand-written, not
# planned: the planner of later issues replaces it through the same TourSource interface.
steps:
  # forklift_1 at (7, 6)
  - move: [3.5, 4.5]
  - turn_deg: 23
  - observe: {pitch_deg: -30, hold_s: 1.0}
  - move: [7.0, 2.5]
  - turn_deg: 90
  - observe: {pitch_deg: -30, hold_s: 1.0}
  - move: [10.5, 6.5]
  - turn_deg: 180
  - observe: {pitch_deg: -30, hold_s: 1.0}
  - observe: {pitch_deg: -15, roll_deg: 20, hold_s: 1.0}
  # crates_2 at (15.5, 5.5)
  - move: [12.5, 3.0]
  - turn_deg: 40
  - observe: {pitch_deg: -30, hold_s: 1.0}
  - move: [18.5, 4.0]
  - turn_deg: 153
  - observe: {pitch_deg: -30, hold_s: 1.0}
  # forklift_3 at (23.5, 7)
  - move: [23.5, 3.0]
  - turn_deg: 90
  - observe: {pitch_deg: -30, hold_s: 1.0}
  - move: [26.5, 3.5]
  - move: [26.5, 9.0]
  - turn_deg: -146
  - observe: {pitch_deg: -30, hold_s: 1.0}
  # forklift_2 at (21, 23.5)
  - move: [24.5, 13.5]
  - move: [22.5, 15.5]
  - move: [23.0, 20.5]
  - turn_deg: 124
  - observe: {pitch_deg: -30, hold_s: 1.0}
  - move: [24.5, 24.5]
  - move: [21.0, 27.2]
  - turn_deg: -90
  - observe: {pitch_deg: -30, hold_s: 1.0}
  # crates_1 at (8, 22)
  - move: [15.0, 24.0]
  - move: [11.5, 22.0]
  - turn_deg: 180
  - observe: {pitch_deg: -30, hold_s: 1.0}
  - move: [8.5, 25.5]
  - turn_deg: -90
  - observe: {pitch_deg: -30, hold_s: 1.0}
  - move: [5.0, 25.0]
  - move: [4.5, 19.5]
  - turn_deg: 35
  - observe: {pitch_deg: -30, hold_s: 1.0}
