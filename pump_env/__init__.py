"""pump-env: scenarios, sensors, Gymnasium environments, benchmark and CLI for pump health.

Built on :mod:`dynamics` (the pump simulator) and :mod:`faults` (fault models).
"""

__version__ = "0.1.0"
