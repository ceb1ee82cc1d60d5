name: low-inlet
description: the suction-port pressure falls from the reservoir's to 0.6 bar below it (an unpressurised reservoir at altitude, a clogging suction filter) at 85 % of the rated opening, 4600 rpm; the chambers cavitate, their filling loss grows until the swash is on its stop and the pressure falls
duration: 1.2
output_rate: 1000
load_opening: {kind: constant, value: 0.85}
inlet_pressure: {kind: ramp, start: 0.2, end: 1.0, before: 0.0, after: -60000.0}
