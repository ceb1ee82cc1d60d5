"""Constitutive laws shared by several blocks: orifices, friction, contacts, gaps, and the
trigonometry of fixed angles."""
