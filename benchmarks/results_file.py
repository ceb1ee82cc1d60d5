"""Writing a benchmark's results file (JSON) and figures (PNG) atomically: a temporary
file beside it, then a rename, so a run that stops half-way leaves the committed file as
it was."""

from __future__ import annotations

import json
import os
import pathlib


def write_results(path, result: dict) -> pathlib.Path:
    """``result`` as indented JSON at ``path`` (its folder made if missing); says so."""
    out = pathlib.Path(path)
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = out.with_suffix(".json.tmp")
    tmp.write_text(json.dumps(result, indent=2))
    tmp.replace(out)
    print(f"wrote {out}")
    return out


def save_png(fig, path, dpi: int = 110) -> None:
    """Matplotlib figure ``fig`` as a PNG at exactly ``path``, then closed."""
    import matplotlib.pyplot as plt

    path = pathlib.Path(path)
    tmp = path.with_name(f".{path.stem}.{os.getpid()}.png")
    fig.savefig(tmp, dpi=dpi)
    plt.close(fig)
    os.replace(tmp, path)
