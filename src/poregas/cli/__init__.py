"""The ``poregas`` command line: a thin layer over the Python API.

Each command lives in its own module here and exposes ``register(subparsers)``,
which adds its sub-parser and sets ``func`` to the function that runs it.
"""
