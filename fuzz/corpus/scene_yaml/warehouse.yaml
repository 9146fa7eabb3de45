# Warehouse (POSE Sec. V-A): 39 x 57 m floor, seven forklifts about 3.9 m tall parked in
# narrow aisles between rows of pallet racks. Floor spans [0, 39] x [0, 57]; rows of
# back-to-back racks run along y, aisles between them are about 4.5 m wide.
name: warehouse
profile: sim
size: [39.0, 57.0]
height: 8.0
starts:
  - {x: 1.5, y: 2.0, yaw_deg: 0}
templates:
  forklift:        # counterbalance forklift, forks along +x, mast top 3.9 m
    class: forklift
    parts:
      - {name: chassis, box: [2.0, 1.1, 0.8], at: [0.0, 0.0, 0.5]}
      - {name: counterweight, box: [0.5, 1.1, 0.9], at: [-1.15, 0.0, 0.65]}
      - {name: wheel_fl, box: [0.5, 0.2, 0.5], at: [0.7, 0.6, 0.25]}
      - {name: wheel_fr, box: [0.5, 0.2, 0.5], at: [0.7, -0.6, 0.25]}
      - {name: wheel_rl, box: [0.45, 0.2, 0.45], at: [-0.8, 0.6, 0.225]}
      - {name: wheel_rr, box: [0.45, 0.2, 0.45], at: [-0.8, -0.6, 0.225]}
      - {name: seat, box: [0.5, 0.5, 0.4], at: [-0.3, 0.0, 1.1]}
      - {name: guard_post_fl, box: [0.06, 0.06, 1.3], at: [0.45, 0.5, 1.55]}
      - {name: guard_post_fr, box: [0.06, 0.06, 1.3], at: [0.45, -0.5, 1.55]}
      - {name: guard_post_rl, box: [0.06, 0.06, 1.3], at: [-0.65, 0.5, 1.55]}
      - {name: guard_post_rr, box: [0.06, 0.06, 1.3], at: [-0.65, -0.5, 1.55]}
      - {name: overhead_guard, box: [1.2, 1.1, 0.06], at: [-0.1, 0.0, 2.23]}
      - {name: mast_left, box: [0.12, 0.1, 3.9], at: [1.1, 0.4, 1.95]}
      - {name: mast_right, box: [0.12, 0.1, 3.9], at: [1.1, -0.4, 1.95]}
      - {name: mast_crossbar_top, box: [0.12, 0.9, 0.12], at: [1.1, 0.0, 3.8]}
      - {name: mast_crossbar_mid, box: [0.12, 0.9, 0.12], at: [1.1, 0.0, 2.0]}
      - {name: mast_cylinder, cylinder: {radius: 0.06, height: 2.6}, at: [1.05, 0.0, 1.4]}
      - {name: carriage, box: [0.1, 1.0, 0.5], at: [1.22, 0.0, 0.45]}
      - {name: fork_left, box: [1.1, 0.12, 0.05], at: [1.82, 0.3, 0.1]}
      - {name: fork_right, box: [1.1, 0.12, 0.05], at: [1.82, -0.3, 0.1]}
  rack:            # pallet rack bay, 2.7 m long (x), 1.0 m deep (y), 4.5 m tall, half loaded
    class: rack
    parts:
      - {name: post_1, box: [0.08, 0.08, 4.5], at: [-1.31, -0.46, 2.25]}
      - {name: post_2, box: [0.08, 0.08, 4.5], at: [1.31, -0.46, 2.25]}
      - {name: post_3, box: [0.08, 0.08, 4.5], at: [-1.31, 0.46, 2.25]}
      - {name: post_4, box: [0.08, 0.08, 4.5], at: [1.31, 0.46, 2.25]}
      - {name: beam_1, box: [2.7, 1.0, 0.06], at: [0.0, 0.0, 0.15]}
      - {name: beam_2, box: [2.7, 1.0, 0.06], at: [0.0, 0.0, 1.55]}
      - {name: beam_3, box: [2.7, 1.0, 0.06], at: [0.0, 0.0, 2.95]}
      - {name: beam_4, box: [2.7, 1.0, 0.06], at: [0.0, 0.0, 4.35]}
      - {name: load_1, box: [1.1, 0.9, 1.0], at: [-0.65, 0.0, 0.68]}
      - {name: load_2, box: [1.1, 0.9, 1.1], at: [0.65, 0.0, 2.13]}
      - {name: load_3, box: [1.1, 0.9, 0.9], at: [-0.65, 0.0, 3.43]}
objects:
  # Six double rack rows (16 bays each side), x centres 4.0, 10.5, 17.0, 23.5, 30.0, 36.5.
  - {name: rack_a_w, template: rack, id: 1000, pose: {x: 3.5, y: 6.4, yaw_deg: 90}, repeat: {count: 16, step: [0, 2.8]}}
  - {name: rack_a_e, template: rack, id: 1016, pose: {x: 4.5, y: 6.4, yaw_deg: 90}, repeat: {count: 16, step: [0, 2.8]}}
  - {name: rack_b_w, template: rack, id: 1032, pose: {x: 10.0, y: 6.4, yaw_deg: 90}, repeat: {count: 16, step: [0, 2.8]}}
  - {name: rack_b_e, template: rack, id: 1048, pose: {x: 11.0, y: 6.4, yaw_deg: 90}, repeat: {count: 16, step: [0, 2.8]}}
  - {name: rack_c_w, template: rack, id: 1064, pose: {x: 16.5, y: 6.4, yaw_deg: 90}, repeat: {count: 16, step: [0, 2.8]}}
  - {name: rack_c_e, template: rack, id: 1080, pose: {x: 17.5, y: 6.4, yaw_deg: 90}, repeat: {count: 16, step: [0, 2.8]}}
  - {name: rack_d_w, template: rack, id: 1096, pose: {x: 23.0, y: 6.4, yaw_deg: 90}, repeat: {count: 16, step: [0, 2.8]}}
  - {name: rack_d_e, template: rack, id: 1112, pose: {x: 24.0, y: 6.4, yaw_deg: 90}, repeat: {count: 16, step: [0, 2.8]}}
  - {name: rack_e_w, template: rack, id: 1128, pose: {x: 29.5, y: 6.4, yaw_deg: 90}, repeat: {count: 16, step: [0, 2.8]}}
  - {name: rack_e_e, template: rack, id: 1144, pose: {x: 30.5, y: 6.4, yaw_deg: 90}, repeat: {count: 16, step: [0, 2.8]}}
  - {name: rack_f_w, template: rack, id: 1160, pose: {x: 36.0, y: 6.4, yaw_deg: 90}, repeat: {count: 16, step: [0, 2.8]}}
  - {name: rack_f_e, template: rack, id: 1176, pose: {x: 37.0, y: 6.4, yaw_deg: 90}, repeat: {count: 16, step: [0, 2.8]}}
  # Pillars on the cross aisles.
  - {name: pillar_s, class: pillar, id: 2000, cylinder: {radius: 0.3, height: 8.0}, pose: {x: 7.25, y: 2.5}, repeat: {count: 5, step: [6.5, 0]}}
  - {name: pillar_n, class: pillar, id: 2010, cylinder: {radius: 0.3, height: 8.0}, pose: {x: 7.25, y: 54.5}, repeat: {count: 5, step: [6.5, 0]}}
  # The seven targets: forklifts parked in the aisles and on the north cross aisle.
  - {name: forklift_1, template: forklift, id: 1, target: true, pose: {x: 7.25, y: 15.0, yaw_deg: 90}}
  - {name: forklift_2, template: forklift, id: 2, target: true, pose: {x: 13.75, y: 32.0, yaw_deg: -90}}
  - {name: forklift_3, template: forklift, id: 3, target: true, pose: {x: 20.25, y: 11.0, yaw_deg: 90}}
  - {name: forklift_4, template: forklift, id: 4, target: true, pose: {x: 26.75, y: 40.0, yaw_deg: -90}}
  - {name: forklift_5, template: forklift, id: 5, target: true, pose: {x: 33.25, y: 22.0, yaw_deg: 90}}
  - {name: forklift_6, template: forklift, id: 6, target: true, pose: {x: 12.0, y: 51.5, yaw_deg: 0}}
  - {name: forklift_7, template: forklift, id: 7, target: true, pose: {x: 29.0, y: 51.5, yaw_deg: 180}}
