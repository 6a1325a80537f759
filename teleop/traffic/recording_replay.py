"""`teleop replay FILE.mat` (or a CSV recording): a real person's recording through the live
pipeline on this machine, and a report of the decoded hand against the glove's.

1. reads the recording (a NinaPro file: its database's rate, units and signal kind);
2. trains ``--method`` (default pca, Method 2: DB1 has finger movements, not Method 1's
   gestures) on the ``--train-reps`` repetitions, unless ``--model`` is given;
3. writes the ``--reps`` repetitions (default: the database's test repetitions 2, 5, 7) as an
   MCAP and starts a router on 127.0.0.1, robot_bridge (pybullet), mapper, decoder and
   ``emg_source --source replay`` on it, which plays them at their recorded rate;
4. captures the traffic and writes replay_summary.json (frames published, decoded, applied;
   nRMSE of the decoded psi against the glove's, and the ratio to predicting the training
   mean) and replay.png (decoded sigma and epsilon over the glove's, the SDH's joints).
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path
from typing import Any

import numpy as np
from threadpoolctl import threadpool_limits

from common.calibration import human_map
from common.hand_model import load_hand
from common.keys import KeySpace
from common.messages import EmgFrame, GloveFrame, RobotState, SubspacePoint
from common.method_registry import method_class
from common.recording import Recording
from common.recording_files import ReadOptions, read_recording
from common.session import client_config, open_session
from common.subspace import SubspaceMap
from services.decoder.methods.base import fit_recording, load_method, nrmse
from teleop.evaluation.evaluate import reps
from teleop.launch.launch import local_supervisor
from teleop.launch.processes import port_free, wait_for_port
from teleop.launch.spec import ServiceSpec, one_machine
from teleop.run_report import Capture, operator_stream, robot_states

SERVICES = ("robot_bridge", "mapper", "decoder")
PSI_AXES = ("alpha", "sigma", "epsilon")


def subset(rec: Recording, keep: np.ndarray) -> Recording:
    """The ``keep`` samples (n,) bool of a recording, the glove taken at the EMG stamps; the
    stamps stay as recorded (a replay plays the kept stretches one after the other)."""
    keep = np.asarray(keep, bool)
    idx = np.flatnonzero(keep)
    starts = [0] + [int(i) for i in np.flatnonzero(np.diff(idx) > 1) + 1]
    glove = rec.glove_at_emg()[idx] if rec.has_glove else np.zeros((0, 0))
    stamps = rec.emg_stamp_ns[idx]
    # a continuous stream: each sample one period after the last (the cuts are rest anyway)
    even = stamps[0] + np.rint(np.arange(len(idx)) * 1e9 / rec.rate_hz).astype(np.int64)
    meta = {k: v for k, v in rec.meta.items() if k != "repetitions"}
    meta["segment_starts"] = starts
    if "repetitions" in rec.meta:
        meta["repetitions"] = np.asarray(rec.meta["repetitions"])[idx].tolist()
    return Recording(
        rec.emg[idx],
        even,
        rec.labels[idx],
        glove,
        even if rec.has_glove else np.zeros(0, np.int64),
        rec.rate_hz,
        rec.label_names,
        rec.glove_layout,
        meta,
        sample_type=rec.sample_type,
        units=rec.units,
        signal=rec.signal,
    )


def masks(rec: Recording, train: list[int], play: list[int]) -> tuple[np.ndarray, np.ndarray]:
    """Training and replay samples by repetition; the whole file for both without them."""
    if "repetitions" not in rec.meta:
        whole = np.ones(len(rec.emg), bool)
        return whole, whole
    reps = np.asarray(rec.meta["repetitions"])
    have = sorted(set(reps.tolist()))
    for name, wanted in (("--train-reps", train), ("--reps", play)):
        if not wanted or not set(wanted) <= set(have):
            raise ValueError(f"{name} {wanted}: the file's repetitions are {have}")
    return np.isin(reps, train), np.isin(reps, play)


def train_model(method: str, rec: Recording, human: SubspaceMap, out: Path) -> Path:
    """Fit ``method`` on ``rec`` and save it in ``out``."""
    model = method_class(method)()
    with threadpool_limits(limits=1):  # one BLAS thread: fastest on a busy machine
        fit_recording(model, rec, human, progress=lambda m: print(f"  {m}", flush=True))
    return model.save(out / "model.npz")


def run_pipeline(args, play: Path, model: Path, logs: Path, capture: Capture, seconds: float):
    """Router, robot_bridge, mapper, decoder and the replay source until the replay ends."""
    endpoint = f"tcp/127.0.0.1:{args.port}"
    source = ["--source", "replay", "--file", str(play), "--after", ",".join(SERVICES),
              "--speed", str(args.speed)]  # fmt: skip
    services = [
        ServiceSpec(service="robot_bridge", restart="never"),
        ServiceSpec(service="mapper", restart="never"),
        ServiceSpec(
            service="decoder",
            args=["--method", args.method, "--model", str(model)],
            restart="never",
        ),  # fmt: skip
        ServiceSpec(service="emg_source", args=source, restart="never"),
    ]
    supervisor = local_supervisor(one_machine(endpoint, services), logs)
    observer = None
    try:
        supervisor.start()
        if not wait_for_port("127.0.0.1", args.port, 15):
            raise SystemExit("error: the router did not come up (see logs/router.log)")
        observer = open_session(client_config([endpoint]), 10)
        sub = observer.declare_subscriber(KeySpace().everything, capture.on_sample)
        capture.start()
        deadline = time.monotonic() + seconds / max(args.speed, 1e-3) + 120
        while not supervisor.done("emg_source"):
            supervisor.poll()
            ended = [n for n in ("router", *SERVICES) if supervisor.done(n)]
            if ended or time.monotonic() > deadline:
                who = ended[0] if ended else "emg_source"
                raise SystemExit(f"error: {who} stopped early (see {logs / who}.log)")
            time.sleep(0.1)
        if supervisor.returncode("emg_source") != 0:
            raise SystemExit(f"error: the replay failed (see {logs / 'emg_source.log'})")
        settle = time.monotonic() + 2.0  # the last frames' way through decoder and mapper
        while time.monotonic() < settle:
            time.sleep(0.05)
        capture.stop()
        sub.undeclare()
    finally:
        supervisor.shutdown()
        if observer is not None:
            observer.close()


def decoded_against_glove(
    capture: Capture, human: SubspaceMap, train_mean: np.ndarray
) -> dict[str, Any]:
    """Frames and the decoded psi's nRMSE against the glove's psi at the same EMG stamps."""
    msgs = capture.by_type()
    emg = operator_stream(msgs[EmgFrame])
    psi: list[SubspacePoint] = sorted(msgs[SubspacePoint], key=lambda m: m.source_seq)
    glove: list[GloveFrame] = sorted(msgs[GloveFrame], key=lambda m: m.stamp_ns)
    states = robot_states(msgs[RobotState])
    out: dict[str, Any] = {
        "frames": {
            "published": len(emg),
            "decoded": len(psi),
            "lost": len({f.seq for f in emg} - {p.source_seq for p in psi}),
            "applied": states[-1].commands_applied if states else 0,
        }
    }
    if not psi or not glove:
        out["error"] = "no decoded points or no glove frames captured"
        return out
    tg = np.array([g.stamp_ns for g in glove], float)
    truth_all = human.to_subspace(np.array([g.angles_rad for g in glove]))
    tp = np.array([p.source_stamp_ns for p in psi], float)
    truth = np.stack([np.interp(tp, tg, truth_all[:, k]) for k in range(3)], axis=1)
    decoded = np.array([p.psi for p in psi])
    err = nrmse(decoded, truth)
    base = nrmse(np.broadcast_to(train_mean, truth.shape), truth)
    out["nrmse"] = {a: round(float(e), 4) for a, e in zip(PSI_AXES, err, strict=True)}
    out["ratio_to_mean_predictor"] = {
        a: round(float(e / b), 4) if b > 0 else None
        for a, e, b in zip(PSI_AXES, err, base, strict=True)
    }
    first, last = emg[0].stamp_ns, emg[-1].stamp_ns
    out["replayed_s"] = round((last - first) / 1e9, 2)
    published = np.array([f.published_ns for f in emg], float)
    out["wall_s"] = round((published[-1] - published[0]) / 1e9, 2)
    out["series"] = {"t_s": (tp - tp[0]) / 1e9, "decoded": decoded, "truth": truth}
    t_robot = (np.array([s.stamp_ns for s in states], float) - tp[0]) / 1e9
    during = t_robot >= 0.0
    if during.any():
        out["robot"] = {
            "t_s": t_robot[during],
            "joints_rad": np.array([s.positions_rad for s in states])[during],
            "names": list(states[0].joint_names),
        }
    return out


def write_plot(result: dict[str, Any], path: Path, title: str) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    series = result["series"]
    fig, axes = plt.subplots(3, 1, figsize=(11, 8), sharex=True)
    for ax, k in zip(axes[:2], (1, 2), strict=True):
        ax.plot(series["t_s"], series["truth"][:, k], "k", lw=1.0, label="glove")
        ax.plot(series["t_s"], series["decoded"][:, k], "tab:red", lw=0.8, label="decoded (live)")
        ax.set_ylabel(PSI_AXES[k])
        ax.legend(loc="upper right", fontsize=8)
    robot = result.get("robot")
    if robot:
        for j, name in enumerate(robot["names"]):
            axes[2].plot(robot["t_s"], robot["joints_rad"][:, j], lw=0.8, label=name)
        axes[2].legend(loc="upper right", fontsize=7, ncol=4)
    axes[2].set_ylabel("SDH joints (rad)")
    axes[2].set_xlabel("time (s)")
    fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)


def main(args: argparse.Namespace) -> int:
    """Run the replay through the pipeline; 0 when every frame was decoded."""
    if not port_free("127.0.0.1", args.port):
        raise SystemExit(f"error: port {args.port} on 127.0.0.1 is in use: pass --port")
    out: Path = args.out
    logs = out / "logs"
    logs.mkdir(parents=True, exist_ok=True)
    try:
        rec = read_recording(args.file, ReadOptions.from_args(args))
        for notice in rec.meta.get("notices", []):
            print(f"  {notice}", flush=True)
        human = human_map(load_hand(args.human), None)
        train_mask, play_mask = masks(rec, reps(args.train_reps), reps(args.reps))
        train = subset(rec, train_mask)
        print(f"[1/3] {args.method} on {train.duration_s:.0f} s of {args.file}", flush=True)
        model = args.model or train_model(args.method, train, human, out)
        load_method(model, args.method)  # refused here, not in the decoder, when unfit
        train_mean = human.to_subspace(train.glove_rad).mean(axis=0) if train.has_glove else None
        play = subset(rec, play_mask)
        play_file = play.save(out / "replayed.mcap")
    except ValueError as exc:
        raise SystemExit(f"error: {exc}") from exc
    if train_mean is None:
        raise SystemExit(f"error: {args.file} has no glove to compare the decoded hand with")
    print(f"[2/3] replaying {play.duration_s:.1f} s at its rate through the pipeline", flush=True)
    capture = Capture()
    run_pipeline(args, play_file, model, logs, capture, play.duration_s)
    result = decoded_against_glove(capture, human, train_mean)
    if "series" in result:
        write_plot(result, out / "replay.png", f"teleop replay {Path(args.file).name}: "
                   f"{args.method} decoded live against the glove")  # fmt: skip
    summary = {k: v for k, v in result.items() if k not in ("series", "robot")}
    summary.update(file=str(args.file), method=args.method, model=str(model))
    (out / "replay_summary.json").write_text(json.dumps(summary, indent=2))
    frames = summary["frames"]
    ok = frames["lost"] == 0 and frames["decoded"] == frames["published"] > 0
    ratio = summary.get("ratio_to_mean_predictor", {})
    print(
        f"[3/3] {'OK' if ok else 'LOSS'}: {frames['published']} frames published, "
        f"{frames['decoded']} decoded, {frames['lost']} lost, {frames['applied']} applied; "
        f"{summary.get('replayed_s', 0)} s replayed in {summary.get('wall_s', 0)} s; "
        + ", ".join(
            f"{a} nRMSE {summary['nrmse'][a]:.3f} ({ratio[a]:.2f}x the mean predictor)"
            for a in ("sigma", "epsilon")
            if a in summary.get("nrmse", {})
        )  # fmt: skip
        + f"; see {out / 'replay_summary.json'} and {out / 'replay.png'}",
        flush=True,
    )
    return 0 if ok else 1
