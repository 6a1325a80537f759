"""Robot bridge: hand commands in, the robot's joint state (with per-finger stalls) out, for one
backend chosen by ``--backend`` in service.py: the pybullet simulation and the pick-and-place
rig (``sim/``), a Schunk SDH2 over serial or TCP (``sdh2/``) or a ROS 2 robot over rmw_zenoh
(``ros2/``). Here beside them: the entry point, the device contract every real robot meets
(device.py), the node that drives one (device_node.py) and its command line
(device_service.py), and the stall rule the backends share (stall.py). The rooms import
``common`` and this folder's shared files, never each other's (the real-robot command line
takes the SDH's URDF from ``sim/models``) and never another service."""
