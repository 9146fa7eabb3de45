name: hall_a
size: [12, 12]
height: 5
starts: [{x: 2, y: 6}]
objects:
  - name: tower
    id: 1
    class: machine
    target: true
    pose: {x: 6, y: 6}
    parts:
      - {name: base, box: [2, 1, 1], at: [0, 0, 0.5]}
      - {name: column, box: [0.5, 0.5, 3.5], at: [0.5, 0, 1.75]}
