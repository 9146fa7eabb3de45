map:
  resolution_m: 0.2
posture:
  pitches_deg: [-20, 0, 20]
