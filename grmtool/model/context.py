"""What every step of the compile reads: the validated spec, the YAML line of each key
(for one-line errors naming file, key and line), the angle unit; and the condition numbers
at which a matrix of the compile is refused (singular) or warned about.
"""
from __future__ import annotations

import numpy as np

from ..errors import MechanismError
from ..schema import LineMap, MechanismSpec, key_path

SINGULAR_COND = 1e12
WARN_COND = 1e8



class CompileContext:
    def __init__(self, spec: MechanismSpec, lines: LineMap | None, file: str | None):
        self.spec = spec
        self.lines = lines or LineMap()
        self.file = file
        self.to_rad = np.pi / 180.0 if spec.angle_unit == "deg" else 1.0

    def joint_into(self, link_name: str) -> str:
        """The name of the joint whose child is the link ``link_name``."""
        return next(name for name, js in self.spec.joints.items() if js.child == link_name)

    def fail(self, path: tuple, message: str) -> MechanismError:
        return MechanismError(message, file=self.file, key=key_path(path) or None,
                              line=self.lines.line_of(path))
