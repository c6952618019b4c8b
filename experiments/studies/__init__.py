"""Studies beyond the tables, each ``python -m experiments.studies.<name>`` (``make <name>``)."""
