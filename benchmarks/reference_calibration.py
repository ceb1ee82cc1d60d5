"""The reference detector's threshold, calibrated on ``detect-v3``'s ``val`` split alone.

``agents.reference.ReferenceDetector`` thresholds CUSUMs of model-based residuals. Run on
the 1000 val flights (about 12 healthy flight hours) at its base threshold, its alarm
statistic (the largest CUSUM over that threshold) gives the operating curve on val
(:mod:`pump_env.benchmark.curves`); the calibrated threshold is the lowest level whose
val false-alarm rate is within the aim, 0.1 per flight hour, times the base threshold.
No test or shift split is run. ``agents.reference.THRESHOLD`` must be the one recorded
here (a test holds it to the results file, and to today's model version).

Usage: ``python benchmarks/reference_calibration.py [--json PATH]`` (a few minutes on 2
cores).
"""

from __future__ import annotations

import argparse
import json
import os
import pathlib

from agents import reference
from pump_env.benchmark.runner import evaluate
from pump_env.benchmark.suites import suite
from pump_env.versions import MODEL_VERSION

AIM = 0.1  # false alarms per flight hour
BASE = 10.0  # the threshold the statistic is measured at
OUT = pathlib.Path(__file__).parent / "results" / "reference-calibration.json"


def calibrate(curve: dict, base: float = BASE, aim: float = AIM) -> dict:
    """The lowest level of a val ``curve`` whose false-alarm rate is within ``aim``, as a
    threshold (``level`` x ``base``), with the val numbers there."""
    for level, rate, fa in zip(curve["levels"], curve["event_detection_rate"], curve["false_alarms_per_flight_hour"]):
        if fa <= aim:
            return {"threshold": level * base, "level": level, "val_event_detection_rate": rate,
                    "val_false_alarms_per_flight_hour": fa}
    raise ValueError("no level of the curve is within the aim")


def main(argv=None) -> dict:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--json", default=str(OUT))
    args = parser.parse_args(argv)
    result = evaluate(f"reference={BASE}", "detect-v3", "val", num_envs=40)
    chosen = calibrate(result["operating_curve"])
    out = {"model_version": MODEL_VERSION, "suite_hash": suite("detect-v3").version_hash(),
           "agent_version": reference.ReferenceDetector.version, "base_threshold": BASE, "aim": AIM,
           **chosen, "val_healthy_flight_hours": result["metrics"]["healthy_flight_hours"],
           "val_partial_auc": result["operating_curve"]["partial_auc"], "val_curve": result["operating_curve"]}
    path = pathlib.Path(args.json)
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    tmp.write_text(json.dumps(out, indent=1) + "\n")
    os.replace(tmp, path)
    print(f"threshold {chosen['threshold']:.4g} (level {chosen['level']:.4g} x {BASE:g}): val detects "
          f"{100 * chosen['val_event_detection_rate']:.0f} % of events at "
          f"{chosen['val_false_alarms_per_flight_hour']:.2f} false alarms/FH over "
          f"{out['val_healthy_flight_hours']:.1f} healthy FH; wrote {path}")
    return out


if __name__ == "__main__":
    main()
