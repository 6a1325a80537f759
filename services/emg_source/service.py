"""emg_source service: a synthetic operator publishing EMG, glove angles and wrist pose.

EMG goes out as frames of ``--samples-per-frame`` int8 samples (2, as a Myo) at ``--rate-hz``
(200) on a steady source clock; glove angles (rad) and the wrist pose at their own rates.
"""

from __future__ import annotations

import argparse
import logging
import sys
from pathlib import Path

from common.arguments import ArgumentParser
from common.glove_calibration import GloveCalibration
from common.hand_model import HandModelError, load_hand
from common.method_registry import method_names
from common.recording import RecordingError
from common.recording_files import ReadOptions, add_reading_args, read_recording
from common.runtime import ServiceRuntime, add_service_args, setup_logging
from services.emg_source.cyberglove.source import CyberGloveSource
from services.emg_source.decoder_check import DecoderCheck
from services.emg_source.myo import protocol as myo_protocol
from services.emg_source.myo.source import MyoSource
from services.emg_source.replay.source import ReplaySource
from services.emg_source.simulated_operator.body import instructions
from services.emg_source.simulated_operator.forward_model import AMPLIFIERS
from services.emg_source.simulated_operator.operator import SyntheticOperator
from services.emg_source.simulated_operator.operator_constants import OperatorModel, Traits
from services.emg_source.simulated_operator.scenarios import SCENARIOS
from services.emg_source.simulated_operator.session_file import record_synthetic
from services.emg_source.simulated_operator.synthetic_source import SourceSettings
from services.emg_source.simulated_operator.wiring import Study, build_source

log = logging.getLogger("emg_source")
SOURCES = ("synthetic", "replay", "myo", "cyberglove")
SCENARIO_NAMES = ("free", *SCENARIOS, "prompted", "pick_place")


def build_parser() -> argparse.ArgumentParser:
    ap = ArgumentParser(
        prog="teleop run emg_source",
        description=(
            "Publish forearm EMG and glove angles. Sources: 'synthetic' (a simulated operator, "
            "also the wrist pose), 'replay' (a recorded session: .mcap, CSV file or folder, "
            "NinaPro .mat), 'myo' (a Myo armband over Bluetooth LE), 'cyberglove' (a CyberGlove "
            "on a serial port, glove only). Synthetic scenarios: 'free' moves freely forever; "
            + "; ".join(f"'{name}' {text}" for name, (_, text) in SCENARIOS.items())
            + "; 'prompted' moves freely and performs what `teleop calibrate` and "
            "`teleop collect` prompt; 'pick_place' is a novice of the user study: it watches "
            "the robot's state (robot_bridge --scene pick_place) and picks and places each "
            "object with the gestures of --technique."
        ),
    )
    ap.add_argument(
        "--source", choices=SOURCES, default="synthetic", help="where the data comes from"
    )
    ap.add_argument(
        "--rate-hz",
        type=float,
        help="EMG sample rate of the synthetic source (default: the amplifier's; CSV files: "
        "--csv-rate-hz)",
    )
    ap.add_argument(
        "--samples-per-frame",
        type=int,
        help="EMG samples per message (default: 100 frames/s, 2 samples at a Myo's 200 Hz)",
    )
    ap.add_argument(
        "--glove-rate-hz",
        type=float,
        default=50.0,
        help="glove rate (synthetic; cyberglove polling); 0: no glove",
    )
    ap.add_argument("--hand", default="human", help="human hand model of the glove (name or file)")
    g = ap.add_argument_group("synthetic")
    g.add_argument(
        "--scenario",
        choices=SCENARIO_NAMES,
        default="free",
        help="what the synthetic operator does (simulated_operator/scenarios.py)",
    )
    g.add_argument(
        "--amplifier",
        choices=sorted(AMPLIFIERS),
        default="myo",
        help="what the synthetic EMG looks like: myo (8 int8 channels, 200 Hz), trigno16 (16 "
        "channels in volts, 2 kHz, like a Delsys Trigno), int16 (16 channels of 16-bit "
        "counts, 1 kHz)",
    )
    g.add_argument("--operator", type=int, default=0, help="operator id: fixes the physiology")
    g.add_argument("--seed", type=int, default=0, help="session seed: motion and noise")
    g.add_argument(
        "--band-turn",
        type=int,
        default=0,
        metavar="N",
        help="the armband worn turned by N electrodes from the operator's usual placement (a "
        "new donning: try teleop train --update)",
    )
    g.add_argument("--minutes", type=float, default=2.0, help="length of the training scenario")
    g.add_argument("--tracker-rate-hz", type=float, default=50.0, help="0 to publish no pose")
    g.add_argument("--save", type=Path, metavar="FILE", help="also save the session (.mcap)")
    g.add_argument(
        "--technique",
        default="hybrid",
        metavar="METHOD",
        help="pick_place: the decoding method whose instructions (its card) the operator "
        f"follows: {', '.join(method_names())}",
    )
    g.add_argument(
        "--clock",
        choices=["wall", "sim"],
        default="wall",
        help="pick_place: wall: real time; sim: lockstep with robot_bridge --clock sim "
        "(stamps are simulation time, as fast as the machine allows)",
    )
    g.add_argument(
        "--lookahead",
        type=float,
        default=0.1,
        metavar="S",
        help="pick_place, sim clock: how far the source runs ahead of the newest robot state "
        "(part of the operator's visual delay, which its constants set)",
    )
    g.add_argument(
        "--operator-constants",
        type=Path,
        metavar="FILE",
        help="a JSON object of operator constants (name -> typical value) to use instead of the "
        "defaults (services/emg_source/simulated_operator/operator_constants.py): the person's "
        "hand (tremor, lags, grasp poses) in every scenario, its policy in pick_place",
    )
    g.add_argument(
        "--experience",
        type=int,
        default=0,
        metavar="N",
        help="pick_place: trials of the study the operator did before this session (practice)",
    )
    g.add_argument(
        "--offline",
        action="store_true",
        help="no zenoh: generate the scenario as fast as possible and --save it",
    )
    g = ap.add_argument_group("replay")
    g.add_argument("--file", type=Path, help="recording to replay (.mcap, .csv, folder, .mat)")
    g.add_argument(
        "--speed",
        type=float,
        default=1.0,
        help="1: real time, N: N times faster, 0: as fast as subscribers take it",
    )
    g.add_argument(
        "--wait",
        type=float,
        default=10.0,
        metavar="S",
        help="wait up to S seconds for a subscriber to the EMG before starting",
    )
    g = ap.add_argument_group("myo")
    g.add_argument("--address", help="the band's Bluetooth address (default: find by --name)")
    g.add_argument("--name", default="Myo", help="the band's advertised name")
    g.add_argument(
        "--emg-mode",
        choices=["filtered", "raw"],
        default="filtered",
        help="the band's EMG mode: filtered (its own filter) or raw (unfiltered); both 200 Hz",
    )
    g.add_argument(
        "--scan-timeout",
        type=float,
        default=10.0,
        metavar="S",
        help="seconds to look for the band over Bluetooth",
    )
    g = ap.add_argument_group("cyberglove")
    g.add_argument("--port", help="serial device of the glove, e.g. /dev/ttyUSB0")
    g.add_argument("--baud", type=int, default=115200, help="serial speed of the glove, bit/s")
    add_reading_args(ap)
    add_service_args(ap)
    return ap


def _segments(args: argparse.Namespace):
    if args.scenario in SCENARIOS:
        return SCENARIOS[args.scenario][0](args.minutes)
    return None


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    setup_logging(args.log_level, "emg_source")
    if (
        (args.samples_per_frame is not None and args.samples_per_frame < 1)
        or (args.rate_hz is not None and args.rate_hz <= 0)
        or args.speed < 0
    ):
        raise SystemExit("error: --samples-per-frame and --rate-hz must be positive, --speed >= 0")
    if args.lookahead <= 0:
        raise SystemExit("error: --lookahead must be positive (seconds)")
    if args.scenario == "pick_place":
        try:
            instructions(args.technique)
        except ValueError as exc:
            raise SystemExit(f"error: --technique: {exc}") from exc
        if args.experience < 0:
            raise SystemExit("error: --experience must be >= 0 trials")
    try:
        args.model = (
            OperatorModel.load(args.operator_constants) if args.operator_constants else None
        )
    except ValueError as exc:
        raise SystemExit(f"error: --operator-constants {exc}") from exc
    if args.clock == "sim" and args.scenario != "pick_place":
        raise SystemExit("error: --clock sim needs --scenario pick_place (the robot sets the pace)")
    try:
        hand = load_hand(args.hand)
    except HandModelError as exc:
        raise SystemExit(f"error: {exc}") from exc
    runners = {
        "synthetic": run_synthetic,
        "replay": run_replay,
        "myo": run_myo,
        "cyberglove": run_cyberglove,
    }
    return runners[args.source](args, hand)


def frame_length(args: argparse.Namespace, rate_hz: float) -> int:
    """--samples-per-frame, or 100 frames per second."""
    return args.samples_per_frame or max(1, round(rate_hz / 100.0))


def run_synthetic(args: argparse.Namespace, hand) -> int:
    segments = _segments(args)
    amplifier = AMPLIFIERS[args.amplifier]
    args.rate_hz = args.rate_hz or amplifier.rate_hz
    args.samples_per_frame = frame_length(args, args.rate_hz)
    person = {
        "operator": args.operator,
        "seed": args.seed,
        "fs_hz": args.rate_hz,
        "amplifier": amplifier,
        "band_turn": args.band_turn,
        "dynamics": Traits.for_operator(args.operator, args.model).hand_dynamics(),
    }
    if args.offline:
        if segments is None or args.save is None:
            raise SystemExit("error: --offline needs --save FILE and a finite --scenario")
        rec = record_synthetic(hand, segments, **person)
        rec.save(args.save, samples_per_frame=args.samples_per_frame)
        print(f"saved {rec.duration_s:.0f} s ({len(rec.emg)} samples) to {args.save}")
        return 0
    study = (
        Study(args.technique, args.model, args.experience)
        if args.scenario == "pick_place"
        else None
    )
    op = SyntheticOperator(hand, segments, **person)
    rt = ServiceRuntime.from_args(
        "emg_source",
        args,
        {"source": "synthetic", "scenario": args.scenario, "operator": args.operator},
    )
    settings = SourceSettings(
        rate_hz=args.rate_hz,
        samples_per_frame=args.samples_per_frame,
        glove_rate_hz=args.glove_rate_hz,
        tracker_rate_hz=args.tracker_rate_hz,
        prompted=args.scenario == "prompted",
        save=args.save,
        operator=args.operator,
        seed=args.seed,
    )
    src = build_source(rt, op, settings, study, args.clock == "sim", args.lookahead)
    DecoderCheck(rt, amplifier.channels, args.rate_hz, amplifier.units)
    rt.run()
    return 0 if src.save() else 1


def run_replay(args: argparse.Namespace, hand) -> int:
    if args.file is None:
        raise SystemExit("error: --source replay needs --file FILE")
    try:
        rec = read_recording(args.file, ReadOptions.from_args(args))
    except RecordingError as exc:
        raise SystemExit(f"error: {exc}") from exc
    rt = ServiceRuntime.from_args("emg_source", args, {"source": "replay", "file": str(args.file)})
    src = ReplaySource(rt, rec, frame_length(args, rec.rate_hz), args.speed, args.wait)
    DecoderCheck(rt, rec.emg.shape[1], rec.rate_hz, rec.units, rec.signal)
    for notice in rec.meta.get("notices", []):
        log.info("%s", notice)
    log.info(
        "replaying %.1f s of %d-channel %s %s EMG (%s, %g Hz) from %s",
        rec.duration_s,
        rec.emg.shape[1],
        rec.signal,
        rec.sample_type,
        rec.units,
        rec.rate_hz,
        args.file,
    )
    rt.every(src.period_s, src.tick)
    rt.run()
    return 0


def run_myo(args: argparse.Namespace, hand) -> int:
    rt = ServiceRuntime.from_args(
        "emg_source", args, {"source": "myo", "target": args.address or args.name}
    )
    src = MyoSource(
        rt,
        address=args.address,
        name=args.name,
        emg_mode=args.emg_mode,
        scan_timeout_s=args.scan_timeout,
    )
    DecoderCheck(rt, myo_protocol.CHANNELS, myo_protocol.RATE_HZ, "counts")
    src.start()
    try:
        rt.run()
    finally:
        src.stop()
    return 0


def run_cyberglove(args: argparse.Namespace, hand) -> int:
    if args.port is None:
        raise SystemExit("error: --source cyberglove needs --port DEVICE")
    if args.glove_rate_hz <= 0:
        raise SystemExit("error: --glove-rate-hz must be positive for the cyberglove")
    try:
        if args.glove_calibration:
            calibration = GloveCalibration.from_file(args.glove_calibration, hand.dof)
        else:
            calibration = GloveCalibration.default_for(hand)
            log.warning("no --glove-calibration: raw values spread over the joint limits")
    except ValueError as exc:
        raise SystemExit(f"error: {exc}") from exc
    rt = ServiceRuntime.from_args("emg_source", args, {"source": "cyberglove"})
    src = CyberGloveSource(rt, args.port, hand, calibration, args.baud)
    rt.every(1.0 / args.glove_rate_hz, src.poll)
    try:
        rt.run()
    finally:
        src.close()
    return 0


if __name__ == "__main__":
    sys.exit(main())
