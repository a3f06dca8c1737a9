"""The exceptions of texfrac: one base class, and one class a kind of bad input.

Their messages are the command line's: a ParameterError reads ``h: h (Hurst exponent)
must lie strictly between 0 and 1, got 1.5`` where ``texfrac fbm`` says
``--h: h (Hurst exponent) ...``, and a SceneError reads
``FILE:LINE:COLUMN: FIELD: REASON`` exactly as ``texfrac render`` prints it.
"""

from __future__ import annotations


class TexfracError(Exception):
    """Base class of every error texfrac raises."""

    def __init__(self, message: str) -> None:
        super().__init__(message)
        self.message = message

    def __reduce__(self):
        # Rebuild with the same attributes (pickling across Dask workers).
        return (_rebuild, (type(self), self.message, self._attributes()))

    def _attributes(self) -> dict:
        return {}


def _rebuild(cls, message, attributes):
    return cls(message, **attributes)


class ParameterError(TexfracError, ValueError):
    """A bad argument; ``field`` names it (``h``, ``levels``, ``schedule``, ...)."""

    def __init__(self, message: str, field: str | None = None) -> None:
        super().__init__(message)
        self.field = field

    def _attributes(self) -> dict:
        return {"field": self.field}


class SceneError(TexfracError, ValueError):
    """A bad scene: the file (``<string>`` for scene text), the 1-based line and column
    (None when unknown), the dotted field path (``object[0].radius``; empty for a syntax
    error) and the reason."""

    def __init__(
        self,
        message: str,
        file: str | None = None,
        line: int | None = None,
        column: int | None = None,
        field: str | None = None,
        reason: str | None = None,
    ) -> None:
        super().__init__(message)
        self.file = file
        self.line = line
        self.column = column
        self.field = field
        self.reason = reason

    def _attributes(self) -> dict:
        return {
            "file": self.file,
            "line": self.line,
            "column": self.column,
            "field": self.field,
            "reason": self.reason,
        }


class RenderError(TexfracError, RuntimeError):
    """A render that could not finish: a tile set that cannot be read, a scene the chosen
    renderer cannot draw."""


class VerifyError(TexfracError, RuntimeError):
    """A verification that could not run: POV-Ray or Mitsuba missing, of the wrong
    version or failing, a report folder that cannot be written."""


for _cls in (TexfracError, ParameterError, SceneError, RenderError, VerifyError):
    _cls.__module__ = "texfrac"
