import sys

from services.decoder.service import main

sys.exit(main())
