name: jam-at-closure
description: the paper's dynamic load cycle with a +25 N spool jam from 0.2 s to 0.8 s, caught at rated flow before the closure at 0.25 s
base: paper-jamming-healthy
faults:
  - kind: jamming
    onset: 0.2
    duration: 0.6
    value: 25.0   # N of added breakaway friction (severity 25/40)
