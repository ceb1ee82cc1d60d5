name: paper-jamming
description: the paper's dynamic load cycle with +25 N spool breakaway friction from 0.5 s to 1.1 s (figure 13)
base: paper-jamming-healthy
faults:
  - kind: jamming
    onset: 0.5
    duration: 0.6
    value: 25.0   # N of added breakaway friction (severity 25/40)
