"""``python -m comanip.replay --data DIR --trial ID --out FILE.rrd [--model MODEL.json]``.

The command line of :func:`comanip.replay` (the implementation is
``comanip/_replay.py``; this module only runs it, so that ``comanip.replay``
stays the function).
"""

import sys

from ._replay import main

if __name__ == "__main__":
    sys.exit(main())
