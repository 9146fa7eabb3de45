# Machine shop (the paper's real-robot environment): 11.7 x 18 x 3 m, five machines up to
# about 2.5 m — an engine lathe, two turret milling machines, a vertical and a horizontal
# band saw — with benches, tool cabinets and a pillar. Uses the `real` parameter profile.
name: machine_shop
profile: real
size: [11.7, 18.0]
height: 3.0
starts:
  - {x: 1.0, y: 1.0, yaw_deg: 90}
templates:
  workbench:
    class: workbench
    parts:
      - {name: top, box: [2.0, 0.8, 0.06], at: [0.0, 0.0, 0.87]}
      - {name: leg_1, box: [0.06, 0.06, 0.84], at: [-0.95, -0.35, 0.42]}
      - {name: leg_2, box: [0.06, 0.06, 0.84], at: [0.95, -0.35, 0.42]}
      - {name: leg_3, box: [0.06, 0.06, 0.84], at: [-0.95, 0.35, 0.42]}
      - {name: leg_4, box: [0.06, 0.06, 0.84], at: [0.95, 0.35, 0.42]}
      - {name: drawers, box: [0.6, 0.7, 0.6], at: [0.6, 0.0, 0.4]}
  engine_lathe:       # bed on two pedestals, headstock, tailstock, carriage, splash guard
    class: machine
    parts:
      - {name: pedestal_head, box: [0.6, 0.6, 0.9], at: [-1.1, 0.0, 0.45]}
      - {name: pedestal_tail, box: [0.5, 0.6, 0.9], at: [1.2, 0.0, 0.45]}
      - {name: bed, box: [3.0, 0.5, 0.3], at: [0.0, 0.0, 1.05]}
      - {name: headstock, box: [0.7, 0.6, 0.6], at: [-1.2, 0.0, 1.5]}
      - {name: chuck, cylinder: {radius: 0.15, height: 0.3}, at: [-0.75, 0.0, 1.5]}
      - {name: tailstock, box: [0.3, 0.4, 0.4], at: [1.2, 0.0, 1.4]}
      - {name: carriage, box: [0.4, 0.6, 0.3], at: [0.2, 0.05, 1.35]}
      - {name: splash_guard, box: [3.0, 0.05, 0.9], at: [0.0, -0.32, 1.65]}
      - {name: lamp_post, box: [0.05, 0.05, 0.3], at: [-1.45, -0.32, 2.25]}
  turret_mill:        # Bridgeport-style knee mill: base, column, knee, table, ram, head, motor
    class: machine
    parts:
      - {name: base, box: [0.8, 0.9, 0.3], at: [0.0, 0.0, 0.15]}
      - {name: column, box: [0.6, 0.6, 1.6], at: [-0.1, 0.0, 1.1]}
      - {name: knee, box: [0.5, 0.6, 0.45], at: [0.45, 0.0, 0.85]}
      - {name: saddle, box: [0.45, 0.5, 0.15], at: [0.45, 0.0, 1.15]}
      - {name: table, box: [0.3, 1.3, 0.08], at: [0.45, 0.0, 1.26]}
      - {name: ram, box: [1.0, 0.4, 0.3], at: [0.15, 0.0, 2.05]}
      - {name: head, box: [0.35, 0.35, 0.6], at: [0.6, 0.0, 1.75]}
      - {name: motor, cylinder: {radius: 0.15, height: 0.3}, at: [0.6, 0.0, 2.35]}
  vertical_band_saw:  # cabinet base, table, C-frame column, upper wheel housing
    class: machine
    parts:
      - {name: cabinet, box: [0.8, 0.7, 1.0], at: [0.0, 0.0, 0.5]}
      - {name: table, box: [0.7, 0.7, 0.05], at: [0.05, 0.0, 1.05]}
      - {name: column, box: [0.25, 0.5, 1.0], at: [-0.3, 0.0, 1.5]}
      - {name: upper_housing, box: [0.7, 0.45, 0.45], at: [-0.05, 0.0, 2.05]}
      - {name: blade_guard, box: [0.06, 0.06, 0.6], at: [0.2, 0.0, 1.5]}
  horizontal_band_saw:  # stand, vise, pivoting saw frame (raised), coolant tank
    class: machine
    parts:
      - {name: stand, box: [1.4, 0.6, 0.7], at: [0.0, 0.0, 0.35]}
      - {name: vise, box: [0.4, 0.5, 0.2], at: [0.2, 0.0, 0.8]}
      - {name: pivot_post, box: [0.15, 0.15, 1.2], at: [-0.6, 0.25, 1.3]}
      - {name: saw_frame, box: [1.3, 0.35, 0.4], at: [0.0, 0.1, 1.5]}
      - {name: hydraulic_cylinder, cylinder: {radius: 0.05, height: 0.8}, at: [0.5, 0.28, 1.1]}
      - {name: motor_housing, box: [0.35, 0.35, 0.3], at: [-0.45, 0.1, 2.0]}
objects:
  - {name: lathe, template: engine_lathe, id: 1, target: true, pose: {x: 3.0, y: 4.0}}
  - {name: mill_1, template: turret_mill, id: 2, target: true, pose: {x: 8.0, y: 4.5, yaw_deg: 180}}
  - {name: mill_2, template: turret_mill, id: 3, target: true, pose: {x: 8.0, y: 9.5, yaw_deg: 180}}
  - {name: vertical_saw, template: vertical_band_saw, id: 4, target: true, pose: {x: 3.0, y: 10.5, yaw_deg: 90}}
  - {name: horizontal_saw, template: horizontal_band_saw, id: 5, target: true, pose: {x: 5.5, y: 14.5}}
  - {name: bench_west, template: workbench, id: 100, pose: {x: 0.6, y: 7.5, yaw_deg: 90}}
  - {name: bench_north, template: workbench, id: 101, pose: {x: 9.0, y: 17.4}}
  - {name: tool_cabinet_1, class: cabinet, id: 110, box: [1.0, 0.5, 1.9], pose: {x: 11.2, y: 12.5, yaw_deg: 90}}
  - {name: tool_cabinet_2, class: cabinet, id: 111, box: [1.0, 0.5, 1.9], pose: {x: 11.2, y: 14.0, yaw_deg: 90}}
  - {name: pillar, class: pillar, id: 120, cylinder: {radius: 0.25, height: 3.0}, pose: {x: 5.85, y: 7.0}}
