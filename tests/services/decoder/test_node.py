"""The decoder's node logic on an in-memory bus: frames checked once at the boundary against the
method's stream, provenance carried through, gaps counted, stall flags passed on."""

import copy

import numpy as np
import pytest

from common.messages import EmgFrame, GloveFrame, RobotState, SubspacePoint
from common.subspace import SubspaceMap
from services.decoder.methods.glove import GloveMethod
from services.decoder.methods.matrone import MatroneMethod
from services.decoder.node import EmgNode, GloveNode, attach
from services.emg_source.simulated_operator.scenarios import wrist_protocol
from services.emg_source.simulated_operator.session_file import record_synthetic
from tests.memory import KEYS, Rig


@pytest.fixture(scope="module")
def matrone(human):
    rec = record_synthetic(human, wrist_protocol(hold_s=1.0, repeats=1, sweep_s=1.0), seed=3)
    return MatroneMethod().fit(
        rec.emg, labels=rec.labels, label_names=rec.label_names, rate_hz=rec.rate_hz
    )


def frame(seq, channels=8, rate_hz=200.0, k=2):
    return EmgFrame(
        seq=seq, stamp_ns=1000 + seq, rate_hz=rate_hz, channels=channels,
        samples=[[seq % 5] * channels] * k, published_ns=0,
    )  # fmt: skip


def test_emg_frames_are_checked_against_the_method_stream(matrone):
    rig = Rig()
    rt = rig.runtime("decoder")
    node = attach(rt, matrone, matrone.stepper())
    assert isinstance(node, EmgNode)
    out = rig.tap(KEYS.subspace)
    for msg in (frame(0), frame(1, channels=16), frame(2, rate_hz=1000.0), frame(3), frame(5)):
        rig.put(KEYS.emg, msg)
    rig.settle()
    psi = out.of(SubspacePoint)
    assert [p.source_seq for p in psi] == [0, 3, 5]
    assert [p.source_stamp_ns for p in psi] == [1000, 1003, 1005]
    assert all(p.method == "matrone" and len(p.psi) == 3 for p in psi)
    assert rt.counters["rejected"] == 2 and rt.counters["gaps"] == 1  # 3 -> 5
    assert rt.latency["decode_compute"].figures().count == 3


def test_stall_flags_reach_the_method_when_enough_fingers_stall(matrone):
    rig = Rig()
    node = attach(rig.runtime("decoder"), matrone, matrone.stepper(), stall_fingers=2)

    def state(stalled):
        return RobotState(
            seq=0, stamp_ns=0, joint_names=["a"], positions_rad=[0.0], velocities_rad_s=[0.0],
            efforts_nm=[0.0], finger_names=["f1", "thumb", "f2"], stalled=stalled,
            commands_applied=0, published_ns=0,
        )  # fmt: skip

    rig.put(KEYS.state, state([True, False, False]))
    rig.settle()
    assert not node.stalled
    rig.put(KEYS.state, state([True, True, False]))
    rig.settle()
    assert node.stalled


def test_glove_frames_need_the_method_layout(human):
    method = GloveMethod(human=human.name).fit()
    rig = Rig()
    rt = rig.runtime("decoder")
    assert isinstance(attach(rt, method, method.stepper()), GloveNode)
    out = rig.tap(KEYS.subspace)
    angles = np.linspace(0.0, 0.5, human.dof)

    def glove(seq, layout=human.name, values=angles):
        return GloveFrame(
            seq=seq, stamp_ns=seq, layout=layout, angles_rad=list(values), published_ns=0
        )

    rig.put(KEYS.glove, glove(0))
    rig.put(KEYS.glove, glove(1, layout="human_cyberglove15"))
    rig.put(KEYS.glove, glove(2, values=angles[:15]))
    rig.settle()
    (psi,) = out.of(SubspacePoint)
    np.testing.assert_allclose(psi.psi, SubspaceMap.for_hand(human).to_subspace(angles))
    assert rt.counters["rejected"] == 2


def test_the_status_says_when_frames_stop_coming_and_when_they_flow_again(matrone):
    rig = Rig()
    rt = rig.runtime("decoder")
    attach(rt, matrone, matrone.stepper())
    rig.put(KEYS.emg, frame(0))
    rig.advance(0.5)
    assert "problem" not in rt.info
    rig.advance(1.0)  # 1.5 s without a frame
    assert rt.info["problem"] == "no EMG frames for 1 s" and rt.counters["input_stalls"] == 1
    rig.advance(2.0)
    assert rt.info["problem"] == "no EMG frames for 3 s" and rt.counters["input_stalls"] == 1
    rig.put(KEYS.emg, frame(1))
    rig.settle()
    assert "problem" not in rt.info


def test_a_refused_stream_is_named_in_the_status(matrone):
    rig = Rig()
    rt = rig.runtime("decoder")
    attach(rt, matrone, matrone.stepper())
    assert rt.info["channels"] == 8 and rt.info["rate_hz"] == 200.0
    rig.put(KEYS.emg, frame(0, channels=16))
    rig.settle()
    assert rt.info["problem"] == "refusing EMG frames: frame has 16 channels, the model 8"
    rig.put(KEYS.emg, frame(1))
    rig.settle()
    assert "problem" not in rt.info


class StallLog:
    """The method's real stepper, noting the stall flag each frame was stepped with."""

    def __init__(self, stepper):
        self.stepper, self.flags = stepper, []

    def step(self, samples, stalled):
        self.flags.append(stalled)
        return self.stepper.step(samples, stalled)


def robot_state(stamp_ns, stalled):
    return RobotState(
        seq=0, stamp_ns=stamp_ns, joint_names=["a"], positions_rad=[0.0],
        velocities_rad_s=[0.0], efforts_nm=[0.0], finger_names=["f1", "thumb", "f2"],
        stalled=[stalled] * 3, commands_applied=0, published_ns=0,
    )  # fmt: skip


def at_frame_decoder(matrone, reads_stalls=True):
    method = copy.copy(matrone)
    method.reads_stalls = reads_stalls
    rig = Rig()
    rt = rig.runtime("decoder", block=True)
    steps = StallLog(method.stepper())
    attach(rt, method, steps, robot_state="at-frame", state_delay_s=0.016)
    return rig, rt, steps, rig.tap(KEYS.subspace)


def timed_frame(seq, stamp_ms):
    return frame(seq).model_copy(update={"stamp_ns": stamp_ms * 1_000_000})


def test_at_frame_holds_each_frame_until_its_robot_state_is_known(matrone):
    rig, rt, steps, out = at_frame_decoder(matrone)
    rig.put(KEYS.state, robot_state(0, False))
    rig.put(KEYS.state, robot_state(20_000_000, True))
    for seq, stamp_ms in enumerate((30, 40, 50)):
        rig.put(KEYS.emg, timed_frame(seq, stamp_ms))
    rig.settle()
    # 30 ms wants the state of 14 ms (known: the next is stamped 20); 40 and 50 that of 24
    # and 34 ms, not known until a state stamped later comes
    assert steps.flags == [False] and rt.info["frames_waiting"] == 2
    rig.put(KEYS.state, robot_state(40_000_000, False))
    rig.settle()
    assert steps.flags == [False, True, True]
    assert [p.source_seq for p in out.of(SubspacePoint)] == [0, 1, 2]
    assert rt.info["robot_state"] == "at-frame, 16 ms before"


def test_at_frame_decodes_a_frame_whose_state_does_not_come_after_the_wait(matrone):
    rig, rt, steps, out = at_frame_decoder(matrone)
    rig.put(KEYS.state, robot_state(0, True))
    rig.put(KEYS.emg, timed_frame(0, 500))
    rig.settle()
    assert steps.flags == []
    rig.advance(4.9, step_s=0.1)
    assert steps.flags == []  # a slow bridge is waited for
    rig.advance(0.2, step_s=0.1)  # the bridge stopped: no state of 484 ms will come
    assert steps.flags == [True] and rt.counters["state_waits_cut"] == 1
    assert len(out.of(SubspacePoint)) == 1


def test_at_frame_leaves_a_method_that_reads_no_stall_flags_undelayed(matrone):
    rig, rt, steps, out = at_frame_decoder(matrone, reads_stalls=False)
    rig.put(KEYS.emg, timed_frame(0, 500))
    rig.settle()
    assert steps.flags == [False] and "robot_state" not in rt.info
