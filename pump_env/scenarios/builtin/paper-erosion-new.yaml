name: paper-erosion-new
description: the paper's sweep-and-pulse load (full flow -> zero -> full, 10 % pulses at 0.5 Hz), new edges 2.5 um (figure 14)
duration: 12.0
output_rate: 1000
load_opening:
  kind: sweep-and-pulse
  start: 1.0
  sweep_time: 10.0
  high: 0.9
  low: 0.0
  pulse_amplitude: 0.1
  pulse_period: 2.0
  pulse_width: 0.25
  pulse_start: 0.5
  pulse_end: 12.0
