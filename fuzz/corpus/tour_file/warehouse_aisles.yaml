# Scripted serpentine through the warehouse aisles (used for the simulator's speed
# benchmark): along each aisle 1.2 m east of its centre line (pillars sit on the centre
# lines at the aisle ends), pausing at every forklift for a pitched-up observation.
steps:
  - move: [1.5, 1.2]
  - move: [8.45, 1.2]
  - move: [8.45, 15.0]
  - turn_deg: 180
  - observe: {pitch_deg: -30, hold_s: 1.0}
  - move: [8.45, 50.2]
  - move: [14.95, 50.2]
  - turn_deg: 0
  - observe: {pitch_deg: -30, hold_s: 1.0}
  - move: [14.95, 32.0]
  - turn_deg: 180
  - observe: {pitch_deg: -30, hold_s: 1.0}
  - move: [14.95, 1.2]
  - move: [21.45, 1.2]
  - move: [21.45, 11.0]
  - turn_deg: 180
  - observe: {pitch_deg: -30, hold_s: 1.0}
  - move: [21.45, 50.2]
  - move: [27.95, 50.2]
  - turn_deg: 0
  - observe: {pitch_deg: -30, hold_s: 1.0}
  - move: [27.95, 40.0]
  - turn_deg: 180
  - observe: {pitch_deg: -30, hold_s: 1.0}
  - move: [27.95, 1.2]
  - move: [34.45, 1.2]
  - move: [34.45, 22.0]
  - turn_deg: 180
  - observe: {pitch_deg: -30, hold_s: 1.0}
  - move: [34.45, 50.2]
  - move: [38.2, 50.2]
  - move: [38.2, 56.0]
  - move: [1.2, 56.0]
  - move: [1.2, 2.0]
