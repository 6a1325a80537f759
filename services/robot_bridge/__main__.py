"""`python -m services.robot_bridge`: the same as `teleop run robot_bridge`."""

import sys

from services.robot_bridge.service import main

sys.exit(main())
