"""The robot bridge's node logic: hand commands in, the simulated SDH stepped, its joint state
(with per-finger stalls) out; on the pick-and-place rig also the trials' events. Works on any
:class:`~common.runtime.ServiceRuntime` (zenoh or in-memory bus).

The deadman (wall clock): when no command came for ``command_timeout_s``, the arm stops where it
is and the hand keeps its last targets, so it keeps squeezing what it holds; ``info.robot`` says
``holding: no commands`` until the next command moves it again (``idle: waiting for commands``
before the first, ``moving`` while commands come)."""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

from common.inbound import KEEP_ALL
from common.messages import HandCommand, RobotState, TaskEvent, TaskState
from common.runtime import Rejected, ServiceRuntime
from services.robot_bridge.sawyer.kinematics import SAWYER_ARM
from services.robot_bridge.sim.arm import IIWA, ArmConfig
from services.robot_bridge.sim.frames import FrameSaver
from services.robot_bridge.sim.lockstep import CommandTimeline
from services.robot_bridge.sim.objects import select
from services.robot_bridge.sim.pick_place_scene import Layout, PickPlaceScene
from services.robot_bridge.sim.pick_place_trials import PickPlaceTrials
from services.robot_bridge.sim.sdh_hand import SDH, closure, finger_spread
from services.robot_bridge.sim.simulation import SdhSimulation, SimConfig
from services.robot_bridge.sim.trial_scoring import TIMEOUT_S


@dataclass(frozen=True)
class BridgeSettings:
    """How the bridge runs: rates in Hz, times in s."""

    control_rate_hz: float = 100.0
    state_rate_hz: float = 50.0
    sim_clock: bool = False  # lockstep: step as far as the commands received allow
    latency_s: float = 0.015  # sim clock: modelled pipeline latency, EMG sample -> command
    stall_timeout_s: float = 5.0  # sim clock: step on without commands after this (wall)
    command_timeout_s: float = 0.2  # wall clock: the deadman holds after this without commands
    results: Path | None = None  # pick_place: append trial results here (JSON lines)
    frames: Path | None = None  # pick_place: save PNG pictures of the rig here
    frame_period_s: float = 0.5
    frame_trials: int = 1


def check_command(msg: HandCommand) -> None:
    """Refuse a command for joints this SDH lacks or beyond its joint limits (Rejected)."""
    unknown = set(msg.joint_names) - set(SDH.joint_names)
    if unknown:
        raise Rejected(
            f"command for hand {msg.hand!r} names joints {sorted(unknown)} this SDH lacks"
        )
    outside = SDH.outside_limits(dict(zip(msg.joint_names, msg.positions_rad, strict=True)))
    if outside:
        raise Rejected(f"command #{msg.seq} is outside the joint limits: {outside}")


class BridgeNode:
    """Applies hand commands to a simulated rig, steps it, publishes its state (and on the
    pick-and-place rig the trials' events)."""

    def __init__(
        self,
        rt: ServiceRuntime,
        sim: SdhSimulation | PickPlaceScene,
        settings: BridgeSettings,
        trials: PickPlaceTrials | None = None,
    ):
        self.rt, self.sim, self.trials, self.results = rt, sim, trials, settings.results
        self.sim_clock = settings.sim_clock
        self.timeline: CommandTimeline[HandCommand] = CommandTimeline(settings.latency_s)
        self.stall_timeout_s = settings.stall_timeout_s
        self.command_timeout_s = settings.command_timeout_s
        self.last_command_s: float | None = None  # monotonic time of the last applied command
        self.holding = True
        self.last_progress = self.rt.clock.monotonic()
        self.frames = FrameSaver(settings.frames, settings.frame_period_s, settings.frame_trials)
        self.events = rt.publisher(rt.keys.task, TaskEvent, block=True) if trials else None
        self.event_seq = 0
        self.substeps = max(1, round(1.0 / settings.control_rate_hz / sim.config.timestep_s))
        self.period_s = self.substeps * sim.config.timestep_s
        self.state_every = max(1, round(settings.control_rate_hz / settings.state_rate_hz))
        self.out = rt.publisher(rt.keys.state, RobotState)
        self.pending: HandCommand | None = None
        self.last: HandCommand | None = None
        self.applied = 0
        self.ticks = 0
        self.seq = 0
        self.hop = rt.recorder("mapper_to_bridge")
        self.end_to_end = rt.recorder("source_to_applied")
        rt.counters.update(applied=0, deadman_stops=0)
        rt.info["robot"] = "idle: waiting for commands"
        # lockstep steps by every command's stamp: none may be replaced by a newer one
        keep = KEEP_ALL if self.sim_clock else None
        rt.subscribe(rt.keys.command, HandCommand, self.on_command, check_command, keep)

    def on_command(self, msg: HandCommand) -> None:
        self.hop.add_ns(self.rt.clock.time_ns() - msg.published_ns)
        if self.sim_clock:
            self.timeline.add(msg.source_stamp_ns / 1e9, msg)
            self.rt.counters["superseded"] = self.timeline.out_of_order
            self.advance()
            return
        if self.pending is not None:
            self.rt.counters["superseded"] += 1
        self.pending = msg

    def advance(self, max_ticks: int = 50) -> None:
        """Sim clock: step while the commands received allow it (a few ticks per call, so
        that messages and heartbeats are served in between)."""
        for _ in range(max_ticks):
            if not self.timeline.ready(self.sim.time_s + self.period_s):
                return
            self.tick()

    def watchdog(self) -> None:
        """Sim clock: before the first command, repeat the state for late subscribers; when no
        command has come for --stall-timeout, step on (counted as clock_timeouts)."""
        self.advance()  # what the last command allowed beyond advance's per-call limit
        waited = self.rt.clock.monotonic() - self.last_progress
        if self.timeline.newest_s is None:
            if waited > 0.5:
                self.publish()
                self.last_progress = self.rt.clock.monotonic()
        elif waited > self.stall_timeout_s:
            self.rt.counters["clock_timeouts"] += 1
            self.tick()

    def apply(self, cmd: HandCommand) -> None:
        self.sim.set_hand_targets(dict(zip(cmd.joint_names, cmd.positions_rad, strict=True)))
        if cmd.arm_position_m is not None:
            self.sim.set_wrist_target(cmd.arm_position_m, cmd.arm_orientation_xyzw)
        self.applied += 1
        self.rt.counters["applied"] += 1
        self.last_command_s = self.rt.clock.monotonic()
        if self.holding:
            self.holding = False
            self.rt.info["robot"] = "moving"
        if self.sim_clock:
            self.end_to_end.add_ns(round(self.sim.time_s * 1e9) - cmd.source_stamp_ns)
        else:
            self.end_to_end.add_ns(self.rt.clock.time_ns() - cmd.source_stamp_ns)
        self.last = cmd

    def tick(self) -> None:
        if self.sim_clock:
            cmd = self.timeline.due(self.sim.time_s + self.period_s)
            self.last_progress = self.rt.clock.monotonic()
        else:
            cmd, self.pending = self.pending, None
        if cmd is not None:
            self.apply(cmd)
        elif not self.sim_clock:
            self.deadman()
        self.sim.step(self.substeps)
        self.ticks += 1
        if self.trials is not None:
            self.score()
            if self.trials.current is not None:
                self.frames.maybe_save(self.sim, self.trials.index)  # type: ignore[arg-type]
        if self.ticks % self.state_every == 0:
            self.publish()

    def deadman(self) -> None:
        """Wall clock, no command this tick: hold once the last is ``command_timeout_s`` old."""
        if self.holding or self.last_command_s is None:
            return
        if self.rt.clock.monotonic() - self.last_command_s > self.command_timeout_s:
            self.sim.hold_arm()
            self.holding = True
            self.rt.counters["deadman_stops"] += 1
            self.rt.info["robot"] = "holding: no commands"

    def score(self) -> None:
        assert self.trials is not None and self.events is not None
        done_before = len(self.trials.results)
        for e in self.trials.tick():
            now = self.stamp_ns()
            self.events.put(
                TaskEvent(
                    seq=self.event_seq,
                    stamp_ns=now,
                    trial=e.trial,
                    object=e.object,
                    kind=e.kind,
                    t_s=round(e.t_s, 3),
                    tries=e.tries,
                    done=e.done,
                    success=e.success,
                    published_ns=now,
                )
            )
            self.event_seq += 1
        for result in self.trials.results[done_before:]:
            self.rt.info["trials_done"] = len(self.trials.results)
            if self.results is not None:
                with self.results.open("a") as f:
                    f.write(json.dumps(result.to_json()) + "\n")
        if self.trials.current is not None:
            self.rt.info["object"] = self.trials.current.name
        if self.trials.finished:
            self.rt.stop()

    def stamp_ns(self) -> int:
        return round(self.sim.time_s * 1e9) if self.sim_clock else self.rt.clock.time_ns()

    def publish(self) -> None:
        pos, vel, eff = self.sim.joint_state()
        now = self.stamp_ns()
        view = {}
        if self.trials is not None and self.trials.current is not None:
            view = {"trial": self.trials.index, "object": self.trials.current.name}
            view.update(self.sim.view())  # type: ignore[union-attr]
            view["finger_spread"] = finger_spread(
                dict(zip(SDH.joint_names, pos.tolist(), strict=True))
            )
        task = TaskState(
            object_height_m=self.sim.object_height_m(),
            fingers_in_contact=len(self.sim.fingers_touching_object()),
            lifted=self.sim.object_lifted(),
            hand_closure=closure(dict(zip(SDH.joint_names, pos.tolist(), strict=True))),
            **view,
        )
        self.out.put(
            RobotState(
                seq=self.seq,
                stamp_ns=now,
                joint_names=list(SDH.joint_names),
                positions_rad=pos.tolist(),
                velocities_rad_s=vel.tolist(),
                efforts_nm=eff.tolist(),
                finger_names=list(SDH.fingers),
                stalled=[self.sim.stalled[f] for f in SDH.fingers],
                task=task,
                commands_applied=self.applied,
                last_command_seq=self.last.seq if self.last else None,
                last_command_source_stamp_ns=self.last.source_stamp_ns if self.last else None,
                published_ns=self.rt.clock.time_ns(),
            )
        )
        self.seq += 1
        self.rt.info["lifted"] = task.lifted
        self.rt.info["sim_time_s"] = round(self.sim.time_s, 2)

    def start(self) -> None:
        """Schedule the node on its runtime: real-time ticks, or the lockstep watchdog."""
        if self.sim_clock:
            if self.trials is not None:
                self.score()  # loads the first object
            self.publish()
            self.rt.every(0.05, self.watchdog)
        else:
            self.rt.every(self.period_s, self.tick)


SCENES = ("grasp", "pick_place")

ARMS = {"iiwa": IIWA, "sawyer": SAWYER_ARM}  # the pick-and-place rig's arm


@dataclass(frozen=True)
class SimRig:
    """Which simulated rig: ``scene`` "grasp" (the SDH on a gantry over a table and one
    cylinder) or "pick_place" (the SDH on a 7-DOF arm, the study's objects and trials:
    ``objects`` all, a count or names separated by commas, ``trial_timeout_s`` per object,
    ``practice`` trials first, ``arm`` "iiwa" or "sawyer"); ``timestep_s`` the physics step, s;
    ``gui`` pybullet's window."""

    scene: str = "grasp"
    objects: str = "all"
    trial_timeout_s: float = TIMEOUT_S
    practice: int = 0
    timestep_s: float = 1.0 / 500.0
    gui: bool = False
    arm: str = "iiwa"

    def build(self) -> tuple[SdhSimulation | PickPlaceScene, PickPlaceTrials | None]:
        """The simulation and, on the pick-and-place rig, its trials (ValueError naming what
        is wrong: an unknown scene or object, a practice count the objects cannot give)."""
        if self.scene not in SCENES:
            raise ValueError(f"scene {self.scene!r}: choose one of {', '.join(SCENES)}")
        if self.scene == "grasp":
            return SdhSimulation(SimConfig(timestep_s=self.timestep_s, gui=self.gui)), None
        if self.arm not in ARMS:
            raise ValueError(f"arm {self.arm!r}: choose one of {', '.join(ARMS)}")
        objects = select(self.objects)
        arm = ArmConfig(model=ARMS[self.arm])
        scene = PickPlaceScene(Layout(timestep_s=self.timestep_s), arm, gui=self.gui)
        try:
            trials = PickPlaceTrials(scene, objects, self.trial_timeout_s, self.practice)
        except ValueError as exc:
            scene.close()
            raise ValueError(f"practice: {exc}") from exc
        return scene, trials


def build_bridge(
    rt: ServiceRuntime,
    sim: SdhSimulation | PickPlaceScene,
    trials: PickPlaceTrials | None = None,
    settings: BridgeSettings | None = None,
) -> BridgeNode:
    """The simulated bridge's node on ``rt`` (subscribed to commands, stepping ``sim`` and
    publishing its state), started: the one wiring of the service's main, the in-process
    pipeline and the study. ``sim`` and ``trials`` from :meth:`SimRig.build`."""
    node = BridgeNode(rt, sim, settings or BridgeSettings(), trials)
    node.start()
    return node
