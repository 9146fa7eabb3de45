#.
steps:
  - move: [1.5, 1.2]
  - move: [21.45, 11.0]
  - turn_deg: 312
  - {pitch_dåg: Üÿÿÿÿÿÿ-30, hoIld_1 0.}:
sve:456.0]ov, 2.0]
