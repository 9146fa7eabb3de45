# Factory A (POSE Sec. V-A): 30 x 30 m, three forklifts and two stacked crates, all about
# 4.0 m tall, among racks, pillars, a partition wall and work benches.
name: factory_a
profile: sim
size: [30.0, 30.0]
height: 8.0
starts:
  - {x: 2.0, y: 2.0, yaw_deg: 45}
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
  crate_stack:     # three wooden crates stacked, slightly offset, 4.0 m
    class: crate_stack
    parts:
      - {name: crate_1, box: [1.4, 1.2, 1.35], at: [0.0, 0.0, 0.675]}
      - {name: crate_2, box: [1.3, 1.1, 1.35], at: [0.05, -0.03, 2.025]}
      - {name: crate_3, box: [1.2, 1.0, 1.3], at: [-0.04, 0.05, 3.35]}
  workbench:
    class: workbench
    parts:
      - {name: top, box: [2.0, 0.8, 0.06], at: [0.0, 0.0, 0.87]}
      - {name: leg_1, box: [0.06, 0.06, 0.84], at: [-0.95, -0.35, 0.42]}
      - {name: leg_2, box: [0.06, 0.06, 0.84], at: [0.95, -0.35, 0.42]}
      - {name: leg_3, box: [0.06, 0.06, 0.84], at: [-0.95, 0.35, 0.42]}
      - {name: leg_4, box: [0.06, 0.06, 0.84], at: [0.95, 0.35, 0.42]}
      - {name: drawers, box: [0.6, 0.7, 0.6], at: [0.6, 0.0, 0.4]}
objects:
  - {name: rack_north, template: rack, id: 1000, pose: {x: 4.0, y: 28.8}, repeat: {count: 8, step: [2.8, 0]}}
  - {name: rack_east, template: rack, id: 1010, pose: {x: 28.8, y: 5.0, yaw_deg: 90}, repeat: {count: 5, step: [0, 2.8]}}
  - {name: partition, class: wall, id: 1100, box: [9.0, 0.2, 3.0], pose: {x: 15.0, y: 15.0}}
  - {name: pillar_row_1, class: pillar, id: 1200, cylinder: {radius: 0.35, height: 8.0}, pose: {x: 10.0, y: 10.0}, repeat: {count: 2, step: [10.0, 0]}}
  - {name: pillar_row_2, class: pillar, id: 1210, cylinder: {radius: 0.35, height: 8.0}, pose: {x: 10.0, y: 20.0}, repeat: {count: 2, step: [10.0, 0]}}
  - {name: bench_1, template: workbench, id: 1300, pose: {x: 4.0, y: 14.0, yaw_deg: 90}}
  - {name: bench_2, template: workbench, id: 1301, pose: {x: 25.0, y: 17.0}}
  - {name: forklift_1, template: forklift, id: 1, target: true, scale: [1.0, 1.0, 1.026], pose: {x: 7.0, y: 6.0, yaw_deg: 30}}
  - {name: forklift_2, template: forklift, id: 2, target: true, scale: [1.0, 1.0, 1.026], pose: {x: 21.0, y: 23.5, yaw_deg: 120}}
  - {name: forklift_3, template: forklift, id: 3, target: true, scale: [1.0, 1.0, 1.026], pose: {x: 23.5, y: 7.0, yaw_deg: -90}}
  - {name: crates_1, template: crate_stack, id: 4, target: true, pose: {x: 8.0, y: 22.0, yaw_deg: 10}}
  - {name: crates_2, template: crate_stack, id: 5, target: true, pose: {x: 15.5, y: 5.5, yaw_deg: -15}}
