"""The experiment harness: configs, the shared runner, and one module per experiment.

Run through make (``make table1``, ``make table2``, ``make experiments``); each
experiment reads a strict YAML config from ``configs/`` and writes
``results/<name>/`` atomically with a ``provenance.json``.
"""
