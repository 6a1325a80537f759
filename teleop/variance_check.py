"""`teleop variance-check`: does Method 3 (Matrone) suit this armband placement?

The paper's check: project a recording's EMG onto Matrone's axes C1 (wrist flexion/extension)
and C2 (abduction/adduction) and compare the variance along each axis at rest, during
flexion/extension and during abduction/adduction. An axis that does not vary more during its
own motion than during the other one does not follow that motion, and the method will not work.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np

from common.arguments import ArgumentParser
from common.recording import RecordingError
from common.recording_files import ReadOptions, add_reading_args, read_recording
from services.decoder.artifact import ArtifactError
from services.decoder.filters import EnvelopeFilter
from services.decoder.methods.matrone import (
    FOLLOWS_OVER_OTHER,
    FOLLOWS_OVER_REST,
    MOTIONS,
    MatroneMethod,
    variance_check,
)

# the paper's measurement (Section IV-C): variance along C1 and C2 per condition
PAPER = {
    "rest": ("0.0", "0.0"),
    "flexion/extension": ("66x rest", "0.02"),
    "abduction/adduction": ("", "0.02"),
}


def build_parser() -> argparse.ArgumentParser:
    ap = ArgumentParser(
        prog="teleop variance-check",
        description=__doc__
        + "\nThe recording needs rest (label normal or rest) and labelled wrist motions: e.g. "
        "`teleop collect --gestures flexion,extension,abduction,adduction` or the synthetic "
        "`--scenario wrist`.",
    )
    ap.add_argument("recording", type=Path, help=".mcap recording, CSV folder or .mat")
    ap.add_argument(
        "--model",
        type=Path,
        help="a matrone model (teleop train --method matrone); default: calibrate on the "
        "recording's own MVC holds",
    )
    add_reading_args(ap)
    ap.add_argument("--json", type=Path, metavar="OUT", help="also write the table as JSON")
    return ap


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
