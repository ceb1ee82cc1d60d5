"""When a compiled kernel over a batch of runs spreads the runs over threads."""

#: Batches of at most this many runs are looped over on the calling thread: waking numba's
#: thread pool takes tens of microseconds (milliseconds on a busy machine), more than the
#: few microseconds of noise and sensor work per run (measured on 2 cores).
SERIAL_MAX = 8
