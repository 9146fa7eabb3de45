# Depot (not in the paper; a generalisation scene, never tuned to match anything): a small
# 24 x 16 x 6 m store with shelf rows and 1.6 m aisles in the north half and loaded pallets in
# the south half. Every shelf and pallet stack is a mesh file written by
# scripts/make-depot-meshes.py (OBJ z-up and glTF y-up, metres) into meshes/; every part of
# them is a closed box, and goods touch each other, the pallet decks, the shelf boards and the
# walls. The six targets (pallet stacks) are 1.0-1.85 m tall, below the level LiDAR band's top
# at the profile's standoffs, so tilting helps less than in the paper's scenes.
name: depot
profile: sim
size: [24.0, 16.0]
height: 6.0
starts:
  - {x: 1.5, y: 4.0, yaw_deg: 0}
objects:
  # Shelf rows along x, 12 m (5 bays of 2.4 m) from x = 5 to 17: A against the north wall,
  # B and C back to back; 1.6 m aisles between them. D: two bays against the west wall.
  - {name: shelf_a, class: shelf, id: 100, mesh: meshes/depot_shelf_single.obj, pose: {x: 11.0, y: 15.55}}
  - {name: shelf_b, class: shelf, id: 101, mesh: meshes/depot_shelf_double.obj, pose: {x: 11.0, y: 12.6}}
  - {name: shelf_c, class: shelf, id: 102, mesh: meshes/depot_shelf_double.obj, pose: {x: 11.0, y: 9.2}}
  - {name: shelf_d, class: shelf, id: 103, mesh: meshes/depot_shelf_short.obj, pose: {x: 0.45, y: 12.0, yaw_deg: 90}}
  - {name: pillar, class: pillar, id: 200, cylinder: {radius: 0.25, height: 6.0}, pose: {x: 8.0, y: 6.5},
     repeat: {count: 2, step: [8.0, 0.0]}}
  - {name: workbench, class: workbench, id: 300, box: [2.0, 0.8, 0.9], pose: {x: 21.0, y: 14.8}}
  - {name: goods_pallet, class: goods, id: 301, mesh: meshes/depot_stack_low.gltf, pose: {x: 21.0, y: 11.5, yaw_deg: 90}}
  # The targets: loaded pallets.
  - {name: stack_wall, class: pallet_stack, id: 1, target: true, mesh: meshes/depot_stack_tall.obj,
     pose: {x: 3.6, y: 0.4}}                       # against the south wall
  - {name: stack_pair_low, class: pallet_stack, id: 2, target: true, mesh: meshes/depot_stack_low.gltf,
     pose: {x: 9.6, y: 3.4}}                       # these two touch each other
  - {name: stack_pair_mid, class: pallet_stack, id: 3, target: true, mesh: meshes/depot_stack_mid.gltf,
     pose: {x: 10.8, y: 3.4}}
  - {name: stack_corner, class: pallet_stack, id: 4, target: true, mesh: meshes/depot_stack_wrapped.gltf,
     pose: {x: 23.6, y: 0.6, yaw_deg: 90}}         # in the south-east corner, against both walls
  - {name: stack_row_end, class: pallet_stack, id: 5, target: true, mesh: meshes/depot_stack_double.obj,
     pose: {x: 17.6, y: 9.2}}                      # against the east end of shelf row C
  - {name: stack_open, class: pallet_stack, id: 6, target: true, mesh: meshes/depot_stack_mid.gltf,
     pose: {x: 20.5, y: 5.0, yaw_deg: 30}}
