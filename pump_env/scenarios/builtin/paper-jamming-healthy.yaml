name: paper-jamming-healthy
description: the paper's dynamic load cycle (valve closes at 0.25 s, reopens at 1.25 s), no fault
duration: 1.5
output_rate: 1000
load_opening:
  kind: steps
  initial: 1.0
  steps: [[0.25, 0.0], [1.25, 1.0]]
