# Factory B (POSE Sec. V-A): 36 x 25 m, two machines and two forklifts of about 4.0 m,
# with racks along the long walls, pillars and benches.
name: factory_b
profile: sim
size: [36.0, 25.0]
height: 8.0
starts:
  - {x: 2.0, y: 12.5, yaw_deg: 0}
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
  workbench:
    class: workbench
    parts:
      - {name: top, box: [2.0, 0.8, 0.06], at: [0.0, 0.0, 0.87]}
      - {name: leg_1, box: [0.06, 0.06, 0.84], at: [-0.95, -0.35, 0.42]}
      - {name: leg_2, box: [0.06, 0.06, 0.84], at: [0.95, -0.35, 0.42]}
      - {name: leg_3, box: [0.06, 0.06, 0.84], at: [-0.95, 0.35, 0.42]}
      - {name: leg_4, box: [0.06, 0.06, 0.84], at: [0.95, 0.35, 0.42]}
      - {name: drawers, box: [0.6, 0.7, 0.6], at: [0.6, 0.0, 0.4]}
  machining_center:   # enclosed CNC machining centre with tool changer and spindle housing, 4.0 m
    class: machine
    parts:
      - {name: base, box: [3.2, 2.2, 1.0], at: [0.0, 0.0, 0.5]}
      - {name: enclosure, box: [2.8, 2.0, 1.6], at: [0.0, 0.0, 1.8]}
      - {name: spindle_column, box: [0.9, 0.9, 1.4], at: [-0.6, 0.0, 3.3]}
      - {name: tool_changer, cylinder: {radius: 0.5, height: 1.2}, at: [1.2, 0.9, 2.2]}
      - {name: control_panel, box: [0.3, 0.7, 0.9], at: [1.55, -0.8, 1.45]}
      - {name: chip_conveyor, box: [0.8, 0.5, 0.6], at: [-1.9, 0.6, 0.3]}
  stamping_press:     # straight-side press: bed, two uprights, crown, flywheel, 4.0 m
    class: machine
    parts:
      - {name: bed, box: [2.6, 1.8, 1.0], at: [0.0, 0.0, 0.5]}
      - {name: upright_left, box: [0.5, 1.4, 2.2], at: [-1.0, 0.0, 2.1]}
      - {name: upright_right, box: [0.5, 1.4, 2.2], at: [1.0, 0.0, 2.1]}
      - {name: slide, box: [1.4, 1.1, 0.5], at: [0.0, 0.0, 2.1]}
      - {name: crown, box: [2.8, 1.6, 0.8], at: [0.0, 0.0, 3.6]}
      - {name: flywheel, cylinder: {radius: 0.55, height: 0.4}, at: [0.0, 0.9, 3.4]}
objects:
  - {name: rack_south, template: rack, id: 1000, pose: {x: 6.0, y: 0.7}, repeat: {count: 9, step: [2.8, 0]}}
  - {name: rack_north, template: rack, id: 1010, pose: {x: 6.0, y: 24.3}, repeat: {count: 9, step: [2.8, 0]}}
  - {name: pillars_1, class: pillar, id: 1100, cylinder: {radius: 0.35, height: 8.0}, pose: {x: 9.0, y: 8.0}, repeat: {count: 3, step: [9.0, 0]}}
  - {name: pillars_2, class: pillar, id: 1110, cylinder: {radius: 0.35, height: 8.0}, pose: {x: 9.0, y: 17.0}, repeat: {count: 3, step: [9.0, 0]}}
  - {name: partition, class: wall, id: 1200, box: [0.2, 6.0, 3.0], pose: {x: 18.0, y: 12.5}}
  - {name: bench_1, template: workbench, id: 1300, pose: {x: 4.0, y: 5.0}}
  - {name: bench_2, template: workbench, id: 1301, pose: {x: 31.0, y: 19.5}}
  - {name: machine_1, template: machining_center, id: 1, target: true, pose: {x: 12.0, y: 12.5, yaw_deg: 90}}
  - {name: machine_2, template: stamping_press, id: 2, target: true, pose: {x: 27.0, y: 9.0}}
  - {name: forklift_1, template: forklift, id: 3, target: true, scale: [1.0, 1.0, 1.026], pose: {x: 23.0, y: 19.0, yaw_deg: 180}}
  - {name: forklift_2, template: forklift, id: 4, target: true, scale: [1.0, 1.0, 1.026], pose: {x: 32.0, y: 14.0, yaw_deg: 90}}
