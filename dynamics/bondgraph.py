"""Bond-graph structure of the pump: domains, ports, parameters, blocks, junctions, bonds.

The model is structured *by topology* (seed paper, section 2.2.2): one block per physical
part, power bonds between blocks through typed ports, signal ports where a block is
modulated. This module holds the data types; each block's constitutive laws are compiled
kernels in its own module, listed on the block as :class:`Law` entries, and
:mod:`dynamics.assemble` writes the model's right-hand side from the bonds: it reads
every junction's effort (or common flow) from the element that stores it, passes it to
the laws of the blocks bonded there, and sums their port flows (or efforts) into the
junction's balance. :mod:`dynamics.assemble` documents the naming contract of the laws'
arguments and outputs.
"""

from __future__ import annotations

import enum
from dataclasses import dataclass, field


class Domain(enum.Enum):
    """Physical domain of a port, with its effort and flow variables (SI)."""

    HYDRAULIC = ("hydraulic", "pressure [Pa]", "volume flow [m^3/s]")
    ROTATION = ("rotation", "torque [N m]", "angular velocity [rad/s]")
    TRANSLATION = ("translation", "force [N]", "velocity [m/s]")
    SIGNAL = ("signal", "value", "-")

    @property
    def label(self) -> str:
        return self.value[0]

    @property
    def effort(self) -> str:
        return self.value[1]

    @property
    def flow(self) -> str:
        return self.value[2]


@dataclass(frozen=True)
class Port:
    """A connection point of a block: a power port (effort/flow pair) or a signal port.

    ``state`` names the block's state that *is* the junction variable at this port (the
    pressure of a capacitance on a 0-junction, the common flow of an inertia on a
    1-junction); ``displacement`` names the state integrating that common flow (the swash
    angle of the tilt junction). ``channel`` is the input channel a signal source's port
    carries (:data:`dynamics.layout.INPUT_SPECS`).
    """

    name: str
    domain: Domain
    description: str
    state: str | None = None
    displacement: str | None = None
    channel: str | None = None


@dataclass(frozen=True)
class Law:
    """One compiled constitutive law of a block: a kernel and the names of what it returns.

    The kernel's argument names say what it reads and its ``outputs`` what it gives
    (the contract is in :mod:`dynamics.assemble`); ``junction=True`` marks a law of the
    medium evaluated once per 0-junction whose bulk modulus a block asks for.
    """

    kernel: object
    outputs: tuple[str, ...]
    junction: bool = False


@dataclass(frozen=True)
class Parameter:
    """A block parameter, in SI units, with the range a scenario may set it to.

    ``name`` is local to the block and may itself be dotted (``friction.breakaway``);
    the assembly prefixes the block name to give the global dotted name. A *modulable*
    parameter may be driven by a signal during a run (the paper's fault-injection
    method, section 3.1): the signal is added to the parameter's value.
    """

    name: str
    default: float
    unit: str
    low: float
    high: float
    description: str
    modulable: bool = False

    def __post_init__(self) -> None:
        if not self.low <= self.default <= self.high:
            raise ValueError(
                f"parameter {self.name!r}: default {self.default} outside [{self.low}, {self.high}]"
            )


@dataclass(frozen=True)
class Derived:
    """A derived parameter of a block: a function of parameters alone that a law would
    otherwise recompute at every call of the right-hand side (the tangent of a fixed angle,
    the logarithm of a ratio of radii). It is computed once per parameter vector
    (:meth:`dynamics.layout.Layout.with_derived`), stored after the parameters, and read by
    the laws as a parameter of the block. ``function`` is a compiled kernel (so the value
    has the bits the law computed before), called with the parameters ``of`` names: local
    names of the block, or ``other__name`` for another block's. None of them may be
    modulable, since a modulated parameter changes during a run."""

    name: str
    unit: str
    function: object
    of: tuple[str, ...]
    description: str


@dataclass(frozen=True)
class StateVar:
    """A state variable owned by a block (an energy store of the bond graph).

    ``scale`` is a typical magnitude, used for error control and Jacobian increments.
    """

    name: str
    unit: str
    scale: float
    description: str


@dataclass
class Block:
    """A physical block: its bond-graph content, ports, parameters and states."""

    name: str
    kind: str
    content: str
    ports: tuple[Port, ...]
    parameters: tuple[Parameter, ...]
    states: tuple[StateVar, ...] = ()
    spare_ports: tuple[str, ...] = ()
    laws: tuple[Law, ...] = ()
    derived: tuple[Derived, ...] = ()

    def port(self, name: str) -> Port:
        for p in self.ports:
            if p.name == name:
                return p
        raise KeyError(f"block {self.name!r} has no port {name!r}")


@dataclass(frozen=True)
class Junction:
    """A bond-graph junction: ``0`` (common effort, e.g. one pressure node) or ``1``."""

    name: str
    kind: str  # "0" or "1"
    domain: Domain
    description: str


@dataclass(frozen=True)
class Bond:
    """A power or signal bond from ``block.port`` to a junction or to ``block.port``."""

    source: str
    target: str

    @staticmethod
    def split(end: str) -> tuple[str, str | None]:
        head, _, tail = end.partition(".")
        return head, (tail or None)


@dataclass
class Assembly:
    """The pump as bonded blocks: lists itself, checks its ports, names every parameter."""

    name: str
    blocks: list[Block]
    junctions: list[Junction]
    bonds: list[Bond]
    positions: dict[str, tuple[float, float]] = field(default_factory=dict)
    #: Flow sensors: signal name -> the ports whose inflows (storage included) it sums.
    flow_sensors: dict[str, tuple[str, ...]] = field(default_factory=dict)
    #: The block whose laws give the oil's properties to every other block.
    medium: str = "fluid"

    def block(self, name: str) -> Block:
        for b in self.blocks:
            if b.name == name:
                return b
        raise KeyError(f"no block {name!r} in assembly {self.name!r}")

    def _junction(self, name: str) -> Junction | None:
        for j in self.junctions:
            if j.name == name:
                return j
        return None

    def _end_domain(self, end: str) -> Domain:
        head, tail = Bond.split(end)
        if tail is None:
            j = self._junction(head)
            if j is None:
                raise ValueError(f"bond end {end!r}: no junction named {head!r}")
            return j.domain
        return self.block(head).port(tail).domain

    def check(self) -> None:
        """Raise ``ValueError`` unless every port is bonded exactly once or declared spare,
        every bond joins ends of one domain, and names are unique."""
        names = [b.name for b in self.blocks] + [j.name for j in self.junctions]
        dup = {n for n in names if names.count(n) > 1}
        if dup:
            raise ValueError(f"duplicate block/junction names: {sorted(dup)}")
        used: dict[str, int] = {}
        for bond in self.bonds:
            d1, d2 = self._end_domain(bond.source), self._end_domain(bond.target)
            if d1 is not d2:
                raise ValueError(
                    f"bond {bond.source} -> {bond.target} joins {d1.label} to {d2.label}"
                )
            for end in (bond.source, bond.target):
                if Bond.split(end)[1] is not None:
                    used[end] = used.get(end, 0) + 1
        problems = []
        for b in self.blocks:
            for p in b.ports:
                key = f"{b.name}.{p.name}"
                n = used.get(key, 0)
                if p.name in b.spare_ports:
                    if n:
                        problems.append(f"{key} is declared spare but bonded")
                elif n == 0:
                    problems.append(f"{key} is neither bonded nor declared spare")
                elif n > 1:
                    problems.append(f"{key} is bonded {n} times (use a junction)")
            for s in b.spare_ports:
                b.port(s)
        for j in self.junctions:
            n = sum(j.name in (bd.source, bd.target) for bd in self.bonds)
            if n < 2:
                problems.append(f"junction {j.name} has {n} bond(s); a junction joins at least two")
        if problems:
            raise ValueError("assembly check failed:\n  " + "\n  ".join(problems))

    def parameters(self) -> list[tuple[str, Parameter]]:
        """Every parameter with its global dotted name, in assembly order."""
        return [(f"{b.name}.{p.name}", p) for b in self.blocks for p in b.parameters]

    def derived(self) -> list[tuple[str, Derived, tuple[str, ...]]]:
        """Every derived parameter with its global dotted name and the global names of the
        parameters it is computed from, in assembly order."""
        out = []
        for b in self.blocks:
            for d in b.derived:
                sources = tuple(f"{n.partition('__')[0]}.{n.partition('__')[2]}" if "__" in n
                                else f"{b.name}.{n}" for n in d.of)
                out.append((f"{b.name}.{d.name}", d, sources))
        return out

    def states(self) -> list[tuple[str, StateVar]]:
        """Every state with its global dotted name, in assembly order."""
        return [(f"{b.name}.{s.name}", s) for b in self.blocks for s in b.states]

    def describe(self) -> str:
        """A readable listing of blocks, ports, junctions and bonds."""
        lines = [f"assembly {self.name}: {len(self.blocks)} blocks, "
                 f"{len(self.junctions)} junctions, {len(self.bonds)} bonds", ""]
        for b in self.blocks:
            lines.append(f"[{b.name}] {b.kind}: {b.content}")
            for p in b.ports:
                spare = "  (spare)" if p.name in b.spare_ports else ""
                lines.append(f"    port {p.name:<14} {p.domain.label:<11} {p.description}{spare}")
            for s in b.states:
                lines.append(f"    state {s.name:<13} [{s.unit}] {s.description}")
            for p in b.parameters:
                mod = "  ~modulable" if p.modulable else ""
                lines.append(f"    param {p.name:<28} = {p.default:.6g} {p.unit}{mod}")
            for d in b.derived:
                lines.append(f"    derived {d.name:<26} [{d.unit}] of {', '.join(d.of)}")
        lines.append("")
        lines.append("junctions:")
        for j in self.junctions:
            lines.append(f"    {j.kind}-junction {j.name:<12} {j.domain.label:<11} {j.description}")
        lines.append("")
        lines.append("bonds:")
        for bd in self.bonds:
            lines.append(f"    {bd.source:<32} -- {bd.target}  ({self._end_domain(bd.source).label})")
        return "\n".join(lines)
