"""Simulate the paper's jamming test with and without the jam, and overlay them.

    python examples/paper_jamming.py [--out FOLDER]   # writes FOLDER/paper_jamming.png
"""

import argparse
import pathlib

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from dynamics.simulator import simulate_batch  # noqa: E402
from pump_env import scenarios  # noqa: E402

PANELS = [("p_out", 1e-5, "discharge [bar]"), ("p_control", 1e-5, "control [bar]"),
          ("x_spool", 1e3, "spool [mm]"), ("swash_angle", 57.2958, "swash [deg]")]


def main(argv=None) -> pathlib.Path:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default="pump-env-examples", help="folder for the figure (default: %(default)s)")
    out = pathlib.Path(parser.parse_args(argv).out)
    out.mkdir(parents=True, exist_ok=True)
    jam, healthy = (scenarios.builtin(n) for n in ("paper-jamming", "paper-jamming-healthy"))
    runs = simulate_batch([jam.case(), healthy.case()])  # one compiled call for both pumps
    fig, axes = plt.subplots(4, 1, figsize=(8, 9), sharex=True)
    for ax, (name, scale, label) in zip(axes, PANELS):
        for traj, style, tag in zip(runs, ("-", "--"), ("jammed", "healthy")):
            ax.plot(traj.t, traj[name] * scale, style, lw=1, label=tag)
        ax.axvspan(0.5, 1.1, color="gold", alpha=0.3)
        ax.set_ylabel(label)
    axes[0].legend()
    axes[-1].set_xlabel("time [s]")
    fig.tight_layout()
    path = out / "paper_jamming.png"
    fig.savefig(path, dpi=110)
    plt.close(fig)
    print(f"wrote {path}")
    return path


if __name__ == "__main__":
    main()
