"""trackpy, imported once, quietly, and without the IPython import it does not need here."""

from __future__ import annotations

import logging
import sys
import threading

_LOCK = threading.Lock()


def trackpy_module():
    """The ``trackpy`` module with its logging quieted (warnings only).

    trackpy imports IPython (about 0.4 s) only to ask ``IPython.get_ipython()`` whether it
    runs inside an IPython shell, to pick its log handler. Outside one (IPython not yet
    imported), the answer is None, so IPython is hidden during trackpy's import: the same
    handler, without the import. Inside IPython (or once IPython is imported) nothing is
    hidden; afterwards ``import IPython`` works as usual.
    """
    with _LOCK:
        if "trackpy" not in sys.modules and "IPython" not in sys.modules:
            sys.modules["IPython"] = None  # type: ignore[assignment]
            try:
                import trackpy
            finally:
                if sys.modules.get("IPython", 0) is None:
                    del sys.modules["IPython"]
        import trackpy

        trackpy.quiet()
        logging.getLogger("trackpy").setLevel(logging.WARNING)
    return trackpy
