"""Constitutive laws shared by several blocks: orifices, friction, contacts, gaps."""
