import sys

from services.mapper.service import main

sys.exit(main())
