import sys

from services.robot_bridge.service import main

sys.exit(main())
