"""``python -m comanip.replay --data DIR --trial ID --out FILE.rrd [--model MODEL.json]``.

The command line of :func:`comanip.replay` (the implementation is
``comanip/_replay.py``). ``comanip.replay`` is the function; an explicit
``import comanip.replay`` binds this module to that name instead, so the
module is callable as the function too.
"""

import sys
import types

from ._replay import main, replay


class _CallableModule(types.ModuleType):
    def __call__(self, *args, **kwargs):  # type: ignore[no-untyped-def]
        return replay(*args, **kwargs)


sys.modules[__name__].__class__ = _CallableModule

if __name__ == "__main__":
    sys.exit(main())
