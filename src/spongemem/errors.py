"""Errors raised for bad user input and for physical failures of a run."""


class InputError(ValueError):
    """A parameter is outside its allowed range.

    The message always starts with the parameter's name so that the CLI can print it as the
    one-line error the conventions ask for.
    """

    def __init__(self, field: str, message: str):
        self.field = field
        super().__init__(f"{field}: {message}")


class PassThroughError(RuntimeError):
    """Two rod centrelines crossed (or came closer than the guard allows) during a run."""


def require(cond: bool, field: str, message: str) -> None:
    """Raise :class:`InputError` for ``field`` unless ``cond`` holds."""
    if not cond:
        raise InputError(field, message)
