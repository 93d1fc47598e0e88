"""The project's version: the one place it is written (pyproject.toml reads it from here). A plain constant: reading
it from the installed metadata (importlib.metadata) cost every run ~40 ms of imports."""

__version__ = "0.1.0"
