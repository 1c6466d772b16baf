# An outdoor garden: a lawn with trees and benches beside a paved path.
name: garden
indoor: false
occupancy_resolution: 0.2
regions:
  - name: lawn
    kind: area
    min: [0, 0]
    max: [30, 20]
    ground: grass-merged
    groups:
      - class: tree-merged
        count: 6
        placement: scatter
        clearance: 1.0
        children:
          - {class: bench, relation: beside, probability: 0.5}
      - {class: tree-merged, count: 4, placement: scatter, size: [1.2, 1.2, 1.0]}
      - {class: fence-merged, count: 3, placement: perimeter}
  - name: path
    kind: area
    min: [0, 20]
    max: [30, 25]
    ground: pavement-merged
    groups:
      - {class: bench, count: 2, placement: wall, ground_relation: "on"}
      - {class: fire hydrant, count: 1, placement: wall}
