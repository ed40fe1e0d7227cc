"""Per-trajectory algorithms: pure functions f(mechanism, arrays) -> arrays.

Imports nothing from the CLI, rich or matplotlib.
"""

# the one list of inverse-dynamics engines (API checks, CLI choices, sweep): see
# grmtool.analysis.pick_engine for what "auto" takes
ENGINES: tuple[str, ...] = ("auto", "generated", "compiled", "numpy")
