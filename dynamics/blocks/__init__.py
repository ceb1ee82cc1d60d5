"""One module per physical block of the pump.

Each module declares its block (ports, parameters with units, defaults and ranges,
states) in ``block()`` and holds the compiled equations of that block.
"""
