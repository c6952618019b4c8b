"""The paper's tables: Table 1 (regular vertices) and Table 2 (random spheres), each
``python -m experiments.paper.<name>``."""
