import sys

from services.emg_source.service import main

sys.exit(main())
