"""`python -m services.mapper`: the same as `teleop run mapper`."""

import sys

from services.mapper.service import main

sys.exit(main())
