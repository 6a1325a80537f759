"""`python -m services.emg_source`: the same as `teleop run emg_source`."""

import sys

from services.emg_source.service import main

sys.exit(main())
