"""`python -m services.decoder`: the same as `teleop run decoder`."""

import sys

from services.decoder.service import main

sys.exit(main())
