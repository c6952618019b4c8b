"""The experiment harness: configs, the shared runner, and one module per experiment.

Run through make (``make table1``, ``make table2``, ``make experiments``); each
experiment reads a strict YAML config from ``configs/`` and writes
``results/<name>/`` atomically with a ``provenance.json``.
"""

import sys as _sys

if _sys.argv[:1] == ["-m"]:  # `python -m experiments.<name>`: Ctrl-C while the modules load is one line too
    import os as _os
    import signal as _signal

    def _interrupted_while_loading(signum, frame):
        _os.write(2, b"experiments: interrupted\n")
        _os._exit(130)

    if _signal.getsignal(_signal.SIGINT) is _signal.default_int_handler:
        _signal.signal(_signal.SIGINT, _interrupted_while_loading)
