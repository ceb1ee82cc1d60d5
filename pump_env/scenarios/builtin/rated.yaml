name: rated
description: steady rated point, 4600 rpm, loading valve fully open (160 bar, 27.17 L/min)
duration: 1.0
output_rate: 1000
load_opening: {kind: constant, value: 1.0}
