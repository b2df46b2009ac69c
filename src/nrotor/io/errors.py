"""User-facing errors.

Every mistake in a user's input (a vehicle file, a study file, a catalogue, a
command-line value) raises :class:`InputError`, which names the file, the
field, the offending value and the rule it breaks.  The command line prints the
message and exits with status 2 -- never a traceback.
"""

from __future__ import annotations


class InputError(ValueError):
    """A user input breaks a documented rule.

    Parameters
    ----------
    rule : str
        The rule that is broken, in words ("must be > 0", "n must be even").
    file : str, optional
        The file the value came from (``None`` for Python-API input).
    field : str, optional
        Dotted path of the field (``frame.arm_length_m``, ``row 12, column kv``).
    value : object, optional
        The offending value, as given.

    Examples
    --------
    >>> err = InputError("must be > 0", file="quad.toml", field="mass.total_kg", value=-1)
    >>> str(err)
    'quad.toml: mass.total_kg = -1: must be > 0'
    """

    _MISSING = object()

    def __init__(self, rule: str, *, file: str | None = None, field: str | None = None,
                 value: object = _MISSING):
        self.rule = rule
        self.file = file
        self.field = field
        self.value = None if value is InputError._MISSING else value
        self.has_value = value is not InputError._MISSING
        super().__init__(self._message())

    def _message(self) -> str:
        parts = []
        if self.file:
            parts.append(str(self.file))
        if self.field:
            parts.append(f"{self.field} = {self.value!r}" if self.has_value else self.field)
        elif self.has_value:
            parts.append(f"value {self.value!r}")
        parts.append(self.rule)
        return ": ".join(parts)
