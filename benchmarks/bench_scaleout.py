"""Dataset throughput on Ray beside local worker processes, measured side by side.

Writes the first ``--episodes`` episodes of the diagnose-v2 ``train`` split four ways on
this machine: ``--workers 1`` and ``--workers 2`` (local processes, one episode per job)
and ``--backend ray`` on a local Ray instance of 1 and of 2 CPUs (batches of 8 episodes
per task, each batch stepped through the native vector env). Every file is checked equal
to the first; the time of each includes starting its workers (and Ray). Reports episodes
per second, each run's ratio to ``--workers 1``, and what crosses the network per episode:
a Ray task's arguments and its result, serialised as Ray sends them.

``section(results)`` is the README's scale-out paragraph (between ``<!-- scaleout -->``
and ``<!-- /scaleout -->``), measured numbers and the estimates derived from them; a
test checks that the README holds exactly that for the committed results.

Usage: ``python benchmarks/bench_scaleout.py [--episodes 96] [--json PATH] [--write]``
(default ``benchmarks/results/scaleout.json``; ``--write``: only rewrite the README's
paragraph from the committed results).
"""

from __future__ import annotations

import argparse
import json
import pathlib
import tempfile
import time

import h5py
import numpy as np

from pump_env.datasets import write_dataset

RUNS = (("local", 1), ("local", 2), ("ray", 1), ("ray", 2))
HERE = pathlib.Path(__file__).parent
RESULTS = HERE / "results" / "scaleout.json"
README = HERE.parent / "README.md"
START, END = "<!-- scaleout -->", "<!-- /scaleout -->"
#: Assumptions of the cluster estimate: the head node's link and how fast it appends to
#: the HDF5 file [bytes/s], and the cores of a node.
HEAD_LINK, HEAD_WRITE, NODE_CORES, NODES = 1.25e9, 1.0e9, 16, 100


def _wire_bytes(batch: int = 8) -> tuple[int, int]:
    """Bytes of one dataset task's arguments and of its result per episode, serialised
    the way Ray ships them (pickle protocol 5 with out-of-band buffers)."""
    import pickle

    from pump_env.benchmark.suites import suite
    from pump_env.datasets import episode_batch

    sp = suite("diagnose-v2").split("train")
    args = ("PumpHealth/Diagnose-v3", sp.env_kwargs(), list(sp.seeds)[:batch])
    buffers: list = []
    head = pickle.dumps(episode_batch(*args), protocol=5, buffer_callback=buffers.append)
    result = len(head) + sum(b.raw().nbytes for b in buffers)
    return len(pickle.dumps(args, protocol=5)), result // batch


def section(results: dict) -> str:
    """The README's scale-out paragraph for these results."""
    runs = {(r["backend"], r["cpus"]): r for r in results["runs"]}
    one = runs[("ray", 1)]["episodes_per_s"]
    per_episode = results["result_bytes_per_episode"]
    cluster = one * NODE_CORES * NODES
    head = min(HEAD_LINK, HEAD_WRITE) / per_episode
    lines = [
        f"Measured on this 2-core machine (`python benchmarks/bench_scaleout.py`: the first "
        f"{runs[('local', 1)]['episodes']} episodes of the diagnose-v2 train split, each run's file checked "
        f"equal to `--workers 1`'s, start-up included): "
        + ", ".join(f"{'Ray' if b == 'ray' else '--workers'} {c}: {r['episodes_per_s']:.2f} episodes/s "
                    f"(x{r['ratio_to_workers_1']:.2f})" for (b, c), r in runs.items()) + ".",
        "",
        f"On paper, for a cluster: a task carries its env id, the split's env kwargs and its seeds "
        f"({results['task_argument_bytes']} bytes for 8 episodes) and brings back each 60 s episode as "
        f"{per_episode / 1e6:.2f} MB (601 windows of 100 x 5 float32 readings and their labels). The head "
        f"node receives every episode and appends it to one HDF5 file in order, so it is the bottleneck: "
        f"at {HEAD_LINK * 8 / 1e9:.0f} Gb/s and about {HEAD_WRITE / 1e9:.0f} GB/s of writing it takes "
        f"about {head:.0f} episodes/s. {NODES} nodes of {NODE_CORES} cores at the measured "
        f"{one:.2f} episodes/s per Ray CPU would simulate about {cluster:.0f} episodes/s, so they would wait "
        f"on the head at about {min(head, cluster):.0f} episodes/s (the 2000-episode train split in about "
        f"{2000 / min(head, cluster):.0f} s); about {head / (one * NODE_CORES):.0f} such nodes already fill "
        f"it. Beyond that the remedy is one file per node, merged afterwards; evaluation sends back about "
        f"1 kB per episode and scales with the nodes.",
    ]
    return "\n".join(lines)


def _arrays(path) -> dict:
    with h5py.File(path, "r") as f:
        return {k: v[:] for k, v in f["train"].items()}


def main(argv=None) -> dict:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--episodes", type=int, default=96, help="episodes of the train split per run")
    parser.add_argument("--json", default=str(RESULTS))
    parser.add_argument("--write", action="store_true", help="only rewrite the README paragraph")
    args = parser.parse_args(argv)
    if args.write:
        text = README.read_text()
        before, rest = text.split(START, 1)
        README.write_text(before + START + "\n" + section(json.loads(RESULTS.read_text())) + "\n" + END
                          + rest.split(END, 1)[1])
        return {}
    import ray

    write_dataset("diagnose-v2", "train", pathlib.Path(tempfile.mkdtemp()) / "warm.h5", limit=1,
                  progress=False)  # compiled kernels loaded once, outside the timings
    rows, reference = [], None
    with tempfile.TemporaryDirectory() as tmp:
        for backend, cpus in RUNS:
            path = pathlib.Path(tmp) / f"{backend}{cpus}.h5"
            start = time.perf_counter()
            write_dataset("diagnose-v2", "train", path, workers=cpus, limit=args.episodes, progress=False,
                          backend=backend)
            wall = time.perf_counter() - start
            if backend == "ray":
                ray.shutdown()
            data = _arrays(path)
            reference = reference or data
            same = all(np.array_equal(data[k], reference[k]) for k in reference)
            rows.append({"backend": backend, "cpus": cpus, "episodes": args.episodes, "wall_s": wall,
                         "episodes_per_s": args.episodes / wall, "same_as_workers_1": same})
            print(f"{backend:5s} {cpus} CPU: {wall:6.1f} s, {args.episodes / wall:5.2f} episodes/s, "
                  f"same file: {same}", flush=True)
    base = rows[0]["episodes_per_s"]
    for r in rows:
        r["ratio_to_workers_1"] = r["episodes_per_s"] / base
    task_bytes, result_bytes = _wire_bytes()
    out = {"split": "diagnose-v2/train", "episode_s": 60.0, "runs": rows, "task_argument_bytes": task_bytes,
           "result_bytes_per_episode": result_bytes}
    path = pathlib.Path(args.json)
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_text(json.dumps(out, indent=1))
    tmp.replace(path)
    print(f"wrote {args.json}")
    print(section(out))
    return out


if __name__ == "__main__":
    main()
