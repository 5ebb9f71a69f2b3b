"""The exceptions of microlancet: bad input names its file, line and key; a failed run says why.

A failed *check* (a clearance margin, a verification tolerance) is not an exception: the
result's ``passed`` and ``checks`` say it, as the CLI's exit code 1 does.
"""

from __future__ import annotations


class Error(RuntimeError):
    """A run that failed for a reason other than its input (e.g. a diverged simulation).

    ``str(error)`` is the CLI's message after its ``error: ``.
    """


class InputError(ValueError):
    """Bad input in a design, scene or study file (or in ``Scene.with_values``).

    ``str(error)`` is the CLI's message after its ``error: ``, e.g.
    ``scene.toml:12: key `cutting.mesh_um`: must be positive ...; hint: ...``.

    Attributes:
        file: the file the value came from (``<built-in default.toml>`` for the bundled scene).
        line: 1-based line in that file, or ``None`` when not known.
        key: the dotted key (``cutting.mesh_um``, ``plaque[0].profile_um``), or ``None``.
        hint: how to fix it, or ``None``.
    """

    def __init__(self, message: str, file: str, line: int | None = None, key: str | None = None, hint: str | None = None):
        super().__init__(message)
        self.file = file
        self.line = line
        self.key = key
        self.hint = hint
