"""Simulate the paper's jamming test with and without the jam, and overlay them.

    python examples/paper_jamming.py          # writes paper_jamming.png
"""

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from dynamics.simulator import simulate_batch  # noqa: E402
from pump_env import scenarios  # noqa: E402

jam, healthy = (scenarios.builtin(n) for n in ("paper-jamming", "paper-jamming-healthy"))
runs = simulate_batch([jam.case(), healthy.case()])  # one compiled call for both pumps

fig, axes = plt.subplots(4, 1, figsize=(8, 9), sharex=True)
panels = [("p_out", 1e-5, "discharge [bar]"), ("p_control", 1e-5, "control [bar]"),
          ("x_spool", 1e3, "spool [mm]"), ("swash_angle", 57.2958, "swash [deg]")]
for ax, (name, scale, label) in zip(axes, panels):
    for traj, style, tag in zip(runs, ("-", "--"), ("jammed", "healthy")):
        ax.plot(traj.t, traj[name] * scale, style, lw=1, label=tag)
    ax.axvspan(0.5, 1.1, color="gold", alpha=0.3)
    ax.set_ylabel(label)
axes[0].legend()
axes[-1].set_xlabel("time [s]")
fig.tight_layout()
fig.savefig("paper_jamming.png", dpi=110)
print("wrote paper_jamming.png")
