"""A still of the live view, drawn by `teleop view --snapshot FILE.png` without a display: the
hand as last posed (pybullet's CPU renderer) beside the last seconds of EMG, psi and the
decoder's mode, with the rates. What Foxglove shows live, for a README or a lab notebook."""

from __future__ import annotations

from collections import deque
from pathlib import Path

import numpy as np

from common.messages import EmgFrame, Message, RobotState, Status, SubspacePoint
from teleop.view.foxglove_scene import DEFAULT_WRIST_M, object_position_m
from teleop.view.hand import PosedHand
from teleop.view.topics import MODES, sample_times_ns


class ViewHistory:
    """The last ``span_s`` seconds of one rig's EMG and psi (times: arrival, ns), its latest
    joint angles, wrist and object positions, and each service's rates."""

    def __init__(self, span_s: float = 20.0) -> None:
        self.span_ns = round(span_s * 1e9)
        self.emg: deque[tuple[int, list[float]]] = deque()
        self.psi: deque[tuple[int, list[float], str]] = deque()
        self.joints: dict[str, float] = {}
        self.wrist_m = DEFAULT_WRIST_M
        self.object_m: tuple[float, ...] | None = None
        self.rates_hz: dict[str, dict[str, float]] = {}

    def add(self, msg: Message, t_ns: int) -> None:
        if isinstance(msg, EmgFrame):
            self.emg.extend(zip(sample_times_ns(msg, t_ns), msg.samples, strict=True))
        elif isinstance(msg, SubspacePoint):
            self.psi.append((t_ns, list(msg.psi), msg.mode))
        elif isinstance(msg, RobotState):
            self.joints = dict(zip(msg.joint_names, msg.positions_rad, strict=True))
            task = msg.task
            if task is not None:
                if task.wrist_position_m is not None:
                    self.wrist_m = tuple(task.wrist_position_m)
                self.object_m = object_position_m(task)
        elif isinstance(msg, Status):
            self.rates_hz[msg.service] = dict(msg.rates_hz)
        for buf in (self.emg, self.psi):
            while buf and buf[0][0] < t_ns - self.span_ns:
                buf.popleft()


def render_snapshot(history: ViewHistory, hand: PosedHand, title: str, path: Path) -> None:
    """Write the still as a PNG (about 1400 x 700 px)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    hand.link_poses(history.joints, history.wrist_m)
    image = hand.render(history.object_m)
    fig = plt.figure(figsize=(14, 7), dpi=100)
    grid = fig.add_gridspec(3, 2, width_ratios=(1, 1.6), height_ratios=(2, 1.2, 0.8))
    ax = fig.add_subplot(grid[:, 0])
    ax.imshow(image)
    ax.set_axis_off()
    ax.set_title("robot hand (SDH), joint state")
    t_end = max([t for t, _ in history.emg] + [t for t, _, _ in history.psi] + [0])
    ax_emg = fig.add_subplot(grid[0, 1])
    if history.emg:
        t = (np.array([t for t, _ in history.emg]) - t_end) / 1e9
        x = np.array([row for _, row in history.emg], float)
        step = max(1.0, float(np.percentile(np.abs(x), 99)) * 2)
        for c in range(x.shape[1]):
            ax_emg.plot(t, x[:, c] + c * step, lw=0.6)
        ax_emg.set_yticks([c * step for c in range(x.shape[1])])
        ax_emg.set_yticklabels([f"ch{c + 1}" for c in range(x.shape[1])])
    ax_emg.set_title("EMG, every channel")
    ax_psi = fig.add_subplot(grid[1, 1], sharex=ax_emg)
    ax_mode = fig.add_subplot(grid[2, 1], sharex=ax_emg)
    if history.psi:
        t = (np.array([t for t, _, _ in history.psi]) - t_end) / 1e9
        psi = np.array([p for _, p, _ in history.psi])
        for k, name in enumerate(("alpha (spread)", "sigma (size)", "epsilon (curl)")):
            ax_psi.plot(t, psi[:, k], label=name)
        ax_psi.legend(loc="upper left", fontsize=8)
        ax_mode.step(t, [MODES.index(m) for _, _, m in history.psi], where="post")
    ax_psi.set_title("psi")
    ax_mode.set_yticks(range(len(MODES)))
    ax_mode.set_yticklabels(MODES)
    ax_mode.set_title("decoder mode")
    ax_mode.set_xlabel("time, s (0: the latest sample)")
    rates = ", ".join(
        f"{svc} {r.get('published', max(r.values(), default=0.0)):.0f} Hz"
        for svc, r in sorted(history.rates_hz.items())
    )
    fig.suptitle(f"{title}\npublished: {rates}", fontsize=10)
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path)
    plt.close(fig)
