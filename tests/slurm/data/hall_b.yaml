name: hall_b
size: [10, 14]
height: 4
starts: [{x: 2, y: 3}]
objects:
  - name: press
    id: 1
    class: machine
    target: true
    pose: {x: 5, y: 8}
    parts:
      - {name: body, box: [1.5, 1.5, 2], at: [0, 0, 1]}
