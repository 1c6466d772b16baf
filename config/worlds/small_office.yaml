# Two offices and a corridor; try: graph2nav sim --world config/worlds/small_office.yaml --seed 1 --out /tmp/office
name: small_office
indoor: true
wall_height: 2.7
regions:
  - name: office a
    min: [0, 0]
    max: [6, 5]
    ground: floor-wood
    groups:
      - class: dining table
        count: 2
        placement: wall
        size: [0.7, 1.4, 0.74]
        clearance: 0.3
        children:
          - {class: chair, relation: in front of}
          - {class: laptop, relation: on, probability: 0.8}
          - {class: cup, relation: on, probability: 0.5}
          - {class: backpack, relation: leaning on, probability: 0.4}
      - class: shelf
        count: 1
        placement: wall
        children:
          - {class: book, relation: in, count: 3}
      - {class: potted plant, count: 1, placement: wall}
  - name: office b
    min: [6, 0]
    max: [11, 5]
    ground: floor-other-merged
    groups:
      - class: dining table
        count: 1
        placement: center
        size: [0.9, 1.6, 0.74]
        children:
          - {class: chair, relation: in front of, count: 3}
          - {class: bottle, relation: on, probability: 0.7}
      - {class: tv, count: 1, placement: wall_mounted}
      - {class: refrigerator, count: 1, placement: wall}
  - name: corridor
    min: [0, 5]
    max: [11, 7]
    ground: floor-other-merged
    groups:
      - {class: clock, count: 1, placement: wall_mounted}
doors:
  - {between: [office a, corridor], width: 1.0, offset: 0.5}
  - {between: [office b, corridor], width: 1.0, offset: 0.3}
  - {between: [office a, office b], width: 0.9}
