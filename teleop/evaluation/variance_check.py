"""`teleop variance-check`: the variance along Matrone's axes per motion (the check itself:
variance_check_args.py, its command line)."""

from __future__ import annotations

import argparse
import json
import sys

import numpy as np

from common.recording import RecordingError
from common.recording_files import ReadOptions, read_recording
from services.decoder.artifact import ArtifactError
from services.decoder.filters import EnvelopeFilter
from services.decoder.methods.matrone import (
    FOLLOWS_OVER_OTHER,
    FOLLOWS_OVER_REST,
    MOTIONS,
    MatroneMethod,
    variance_check,
)
from teleop.evaluation.variance_check_args import build_parser

# the paper's measurement (Section IV-C): variance along C1 and C2 per condition
PAPER = {
    "rest": ("0.0", "0.0"),
    "flexion/extension": ("66x rest", "0.02"),
    "abduction/adduction": ("", "0.02"),
}


def run(args: argparse.Namespace) -> dict:
    rec = read_recording(args.recording, ReadOptions.from_args(args))
    if args.model is not None:
        method = MatroneMethod.load(args.model)
        source = str(args.model)
    else:
        method = MatroneMethod().fit(
            rec.emg, labels=rec.labels, label_names=rec.label_names, rate_hz=rec.rate_hz
        )
        source = "calibrated on this recording's MVC holds"
    if method.channels_ != rec.emg.shape[1]:
        raise ValueError(
            f"the model expects {method.channels_} channels, the recording has {rec.emg.shape[1]}"
        )
    env = EnvelopeFilter(
        rec.rate_hz, method.channels_, method.filter_window_s, method.filter_cutoff_hz
    )
    c = method.project(env(rec.emg))
    names = np.asarray(list(rec.label_names) + ["?"])[
        np.where(rec.labels >= 0, rec.labels, len(rec.label_names))
    ]
    names = np.where(names == "normal", "rest", names)
    result = variance_check(c, names, settle=round(method.filter_window_s * rec.rate_hz))
    result.update(
        recording=str(args.recording),
        model=source,
        electrodes=dict(zip(MOTIONS, map(int, method.channels_used_), strict=True)),
    )
    return result


def render(result: dict) -> str:
    rows = result["rows"]
    rest = rows["rest"]
    lines = [
        f"Variance along Matrone's axes: {result['recording']} (model: {result['model']})",
        "electrodes: " + ", ".join(f"{k} {v}" for k, v in result["electrodes"].items()),
        "",
        f"{'condition':<21}{'samples':>8}{'var C1':>10}{'x rest':>8}{'var C2':>10}{'x rest':>8}"
        f"   paper: C1, C2",
    ]
    for name, row in rows.items():
        r1 = row["var_c1"] / max(rest["var_c1"], 1e-12)
        r2 = row["var_c2"] / max(rest["var_c2"], 1e-12)
        p1, p2 = PAPER[name]
        lines.append(
            f"{name:<21}{row['samples']:>8}{row['var_c1']:>10.4f}{r1:>8.1f}"
            f"{row['var_c2']:>10.4f}{r2:>8.1f}   {p1 or '-'}, {p2}"
        )
    yes = {True: "yes", False: "NO"}
    lines += [
        "",
        f"C1 follows flexion/extension:   {yes[result['c1_follows_flexion_extension']]}",
        f"C2 follows abduction/adduction: {yes[result['c2_follows_abduction_adduction']]}",
        f"(an axis follows its motion when its variance during it is >= {FOLLOWS_OVER_REST:g}x "
        f"rest and >= {FOLLOWS_OVER_OTHER:g}x during the other motion; in the paper, with a "
        "Myo, C2 did not)",
    ]
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        result = run(args)
    except (RecordingError, ArtifactError, ValueError) as exc:
        raise SystemExit(f"error: {exc}") from exc
    print(render(result))
    if args.json:
        args.json.write_text(json.dumps(result, indent=2))
        print(f"wrote {args.json}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
