"""The robot bridge's command line for real robots (``--backend sdh2`` and ``--backend ros2``,
with ``--arm sawyer`` the hand on a Sawyer as one rig) and for the ROS 2 mirror; the pybullet
backend is :mod:`services.robot_bridge.service`."""

from __future__ import annotations

import argparse
import logging
import math
from pathlib import Path
from typing import TYPE_CHECKING

from common.hand_model import HandModelError, load_hand
from common.runtime import ServiceRuntime
from common.session import session_from_args
from services.robot_bridge.device import DeviceRefused, HandDevice
from services.robot_bridge.device_node import DeviceBridgeNode, DeviceSettings
from services.robot_bridge.rig_device import RigDevice
from services.robot_bridge.ros1.link import Ros1Link
from services.robot_bridge.ros2.device import Ros2Device, Ros2Topics
from services.robot_bridge.ros2.joint_names import JointMapError, load_joint_map
from services.robot_bridge.ros2.mirror import Ros2Mirror
from services.robot_bridge.ros2.participant import Ros2Participant
from services.robot_bridge.sawyer.device import InteraTopics, SawyerArm
from services.robot_bridge.sawyer.follower import Workspace, WristFollower
from services.robot_bridge.sawyer.kinematics import SAWYER_ARM, SawyerKinematics
from services.robot_bridge.sdh2.device import Sdh2Device
from services.robot_bridge.sdh2.link import parse_device
from services.robot_bridge.sim.simulation import urdf_path

if TYPE_CHECKING:
    import zenoh

log = logging.getLogger("robot_bridge")
DEFAULT_ARM_BASE = (*SAWYER_ARM.base_m, 0.0)  # the Sawyer's base at the table's edge (m, rad)


def add_device_args(ap: argparse.ArgumentParser) -> None:
    g = ap.add_argument_group("real robots (--backend sdh2 or ros2)")
    g.add_argument(
        "--device",
        metavar="URL",
        help="sdh2: serial:///dev/ttyUSB0 (RS232, 115200 8N1) or tcp://192.168.1.42:23 "
        "(the hand's Ethernet port)",
    )
    g.add_argument("--hand", default="schunk_sdh", help="hand model (name or JSON file)")
    g.add_argument(
        "--max-velocity",
        type=float,
        default=1.0,
        metavar="RAD_S",
        help="sdh2: joint velocity limit (also capped by the firmware's own limits)",
    )
    g.add_argument(
        "--current-limit",
        type=float,
        metavar="A",
        help="sdh2: set the motors' current limit, i.e. the grip force (default: keep the hand's)",
    )
    g.add_argument(
        "--keep-powered", action="store_true", help="sdh2: leave the motors powered on exit"
    )
    g.add_argument("--reply-timeout", type=float, default=0.5, metavar="S", help="sdh2: per reply")
    g.add_argument(
        "--reconnect-period",
        type=float,
        default=1.0,
        metavar="S",
        help="retry a lost or unreachable robot this often",
    )
    a = ap.add_argument_group(
        "an arm under the hand (--arm sawyer, with --backend sdh2 or ros2): one rig, one state"
    )
    a.add_argument(
        "--arm",
        choices=["none", "sawyer"],
        default="none",
        help="sawyer: a Rethink Sawyer over Intera's ROS 1 topics through zenoh-bridge-ros1 "
        "(run on the robot's network, default bridging modes); its wrist follows each "
        "command's arm pose, and a fault of either device holds both. With --backend pybullet "
        "--scene pick_place: the simulated rig's arm (default: the KUKA iiwa)",
    )
    a.add_argument(
        "--arm-base",
        default=",".join(f"{v:g}" for v in DEFAULT_ARM_BASE),
        metavar="X,Y,Z,YAW",
        help="where the arm's base stands in the scene's frame (m, m, m, rad about z); the "
        "scene's table top is at z 0.40 m, the object at x 0, y 0; write it with '=' when it "
        "starts with a minus: --arm-base=-0.6,0,0.4,0",
    )
    a.add_argument(
        "--workspace",
        default=",".join(f"{v:g}" for v in (*Workspace().low_m, *Workspace().high_m)),
        metavar="XMIN,YMIN,ZMIN,XMAX,YMAX,ZMAX",
        help="box (m, scene frame) the wrist never leaves: poses outside are clipped into it "
        "and counted (status info.arm_poses_clipped); --workspace=-0.45,... with '='",
    )
    a.add_argument(
        "--arm-speed",
        type=float,
        default=0.3,
        metavar="FRACTION",
        help="joint speed limit as a fraction of the Sawyer's URDF velocity limits",
    )
    a.add_argument(
        "--intera-command-timeout",
        type=float,
        default=0.2,
        metavar="S",
        help="Intera's own deadman (joint_command_timeout): the robot stops by itself when "
        "commands stop for this long",
    )
    a.add_argument("--sawyer-limb", default="right", help="Intera's limb name")
    a.add_argument(
        "--ros1-bridge-namespace",
        default="*",
        metavar="NS",
        help="zenoh-bridge-ros1's BRIDGE_NAMESPACE ('*', its default, matches any)",
    )
    r = ap.add_argument_group("ROS 2 (--backend ros2, --ros2-mirror)")
    r.add_argument(
        "--ros2-keys",
        choices=["rmw_zenoh", "bridge"],
        default="rmw_zenoh",
        help="rmw_zenoh: speak ROS 2's zenoh middleware (ROS nodes with RMW_IMPLEMENTATION="
        "rmw_zenoh_cpp on this router); bridge: the plain keys of zenoh-bridge-ros2dds "
        "(ROS 2 on DDS)",
    )
    r.add_argument("--ros2-domain", type=int, default=0, help="ROS_DOMAIN_ID")
    r.add_argument("--ros2-node", default="teleop_robot_bridge", help="our ROS node name")
    r.add_argument("--ros2-hand-topic", default=Ros2Topics.hand, help="hand targets go here")
    r.add_argument(
        "--ros2-hand-type",
        choices=["trajectory", "joint_state"],
        default="trajectory",
        help="trajectory_msgs/JointTrajectory (ros2_control) or sensor_msgs/JointState",
    )
    r.add_argument(
        "--ros2-wrist-topic",
        default=Ros2Topics.wrist,
        help="wrist target as geometry_msgs/PoseStamped ('' for none)",
    )
    r.add_argument("--ros2-wrist-frame", default="base_link", help="frame_id of the wrist pose")
    r.add_argument("--ros2-state-topic", default="/joint_states", help="the robot's joint states")
    r.add_argument(
        "--ros2-time-from-start",
        type=float,
        default=0.1,
        metavar="S",
        help="trajectory: reach each target in this time",
    )
    r.add_argument(
        "--joint-map",
        type=Path,
        metavar="FILE",
        help="JSON/TOML: our joint names -> the robot's, and effort limits for stall flags "
        "(default: the hand model's ros_joint_names)",
    )
    r.add_argument(
        "--ros2-mirror",
        action="store_true",
        help="also publish our state and command as sensor_msgs/JointState on "
        "/teleop/<rig>/joint_states and /teleop/<rig>/joint_commands (any backend)",
    )


def _checked(args: argparse.Namespace) -> None:
    if args.backend == "sdh2":
        if not args.device:
            raise SystemExit("error: --backend sdh2 needs --device serial:///dev/ttyUSB0 or "
                             "--device tcp://192.168.1.42:23")  # fmt: skip
        try:
            parse_device(args.device)
        except ValueError as exc:
            raise SystemExit(f"error: {exc}") from exc
    elif args.device:
        raise SystemExit(f"error: --device is for --backend sdh2, not {args.backend}")
    if args.arm != "none":
        args.arm_base_pose = _floats(args.arm_base, "--arm-base", (4,))
        box = _floats(args.workspace, "--workspace", (6,))
        try:
            args.workspace_box = Workspace(tuple(box[:3]), tuple(box[3:]))
        except ValueError as exc:
            raise SystemExit(f"error: --workspace: {exc}") from exc
        if not 0 < args.arm_speed <= 1:
            raise SystemExit("error: --arm-speed is a fraction of the joint limits, in (0, 1]")
        if args.intera_command_timeout <= 0:
            raise SystemExit("error: --intera-command-timeout must be positive")
    for flag in ("command_timeout", "max_velocity", "reply_timeout", "reconnect_period"):
        if getattr(args, flag) <= 0:
            raise SystemExit(f"error: --{flag.replace('_', '-')} must be positive")
    if args.current_limit is not None and args.current_limit <= 0:
        raise SystemExit("error: --current-limit must be positive (A)")
    for flag in ("control_rate_hz", "state_rate_hz"):
        if getattr(args, flag) is not None and getattr(args, flag) <= 0:
            raise SystemExit(f"error: --{flag.replace('_', '-')} must be positive")


def _floats(text: str, flag: str, counts: tuple[int, ...]) -> list[float]:
    try:
        values = [float(v) for v in text.split(",")]
    except ValueError:
        values = []
    if len(values) not in counts or not all(math.isfinite(v) for v in values):
        raise SystemExit(f"error: {flag} takes {counts[0]} numbers separated by commas, "
                         f"not {text!r}")  # fmt: skip
    return values


def sawyer_of(args: argparse.Namespace, session: zenoh.Session, rt: ServiceRuntime) -> SawyerArm:
    """The Sawyer of ``--arm sawyer``, its links closed with ``rt``."""
    x, y, z, yaw = args.arm_base_pose
    kinematics = SawyerKinematics((x, y, z), yaw)
    rt.at_close(kinematics.close)
    link = Ros1Link(session, args.ros1_bridge_namespace)
    rt.at_close(link.close)
    follower = WristFollower(kinematics, args.workspace_box, speed_scale=args.arm_speed)
    topics = InteraTopics(limb=args.sawyer_limb, command_timeout_s=args.intera_command_timeout)
    return SawyerArm(link, follower, topics)


def joint_map_of(args: argparse.Namespace):
    try:
        hand = load_hand(args.hand)
        return hand, load_joint_map(hand, args.joint_map, urdf_path())
    except (HandModelError, JointMapError) as exc:
        raise SystemExit(f"error: {exc}") from exc


def participant_of(args: argparse.Namespace, session: zenoh.Session) -> Ros2Participant:
    return Ros2Participant(session, args.ros2_node, domain=args.ros2_domain, mode=args.ros2_keys)


def attach_mirror(rt: ServiceRuntime, session: zenoh.Session, args: argparse.Namespace) -> None:
    """``--ros2-mirror`` on a runtime and the zenoh ``session`` under it (any backend)."""
    _, joint_map = joint_map_of(args)
    node = participant_of(args, session)
    rt.at_close(node.close)
    Ros2Mirror(rt, node, joint_map)


def run_device(args: argparse.Namespace) -> int:
    """``teleop run robot_bridge --backend sdh2|ros2``: until SIGINT/SIGTERM or a refusal."""
    _checked(args)
    hand, joint_map = joint_map_of(args)
    info = {"backend": args.backend, "hand": hand.name}
    session = session_from_args(args)
    rt = ServiceRuntime.on_session("robot_bridge", session, args, info)
    node = None
    if args.backend == "ros2" or args.ros2_mirror:
        node = participant_of(args, session)
        rt.at_close(node.close)
    try:
        device: HandDevice
        if args.backend == "sdh2":
            device = Sdh2Device(
                args.device,
                hand,
                max_velocity_rad_s=args.max_velocity,
                reply_timeout_s=args.reply_timeout,
                current_limit_a=args.current_limit,
                lead_s=args.command_timeout,
            )
        else:
            topics = Ros2Topics(
                hand=args.ros2_hand_topic,
                hand_type=args.ros2_hand_type,
                wrist=args.ros2_wrist_topic or None,
                wrist_frame=args.ros2_wrist_frame,
                state=args.ros2_state_topic,
                time_from_start_s=args.ros2_time_from_start,
            )
            assert node is not None
            device = Ros2Device(node, hand, joint_map, topics)
    except DeviceRefused as exc:
        rt.close()
        raise SystemExit(f"error: {exc}") from exc
    if args.arm == "sawyer":
        device = RigDevice(device, sawyer_of(args, session, rt))
    settings = DeviceSettings(
        control_rate_hz=args.control_rate_hz or 25.0,
        state_rate_hz=args.state_rate_hz or 25.0,
        command_timeout_s=args.command_timeout,
        reconnect_period_s=args.reconnect_period,
        keep_powered=args.keep_powered,
    )
    bridge = DeviceBridgeNode(rt, device, settings)
    rt.at_close(bridge.close)
    if args.ros2_mirror and node is not None:
        Ros2Mirror(rt, node, joint_map)
    bridge.start()
    rt.run()
    return rt.exit_code
