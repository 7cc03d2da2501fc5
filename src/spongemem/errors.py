"""Errors raised for bad user input and for physical failures of a run."""


class InputError(ValueError):
    """A parameter is outside its allowed range.

    The message always starts with the parameter's name so that the CLI can print it as the
    one-line error the conventions ask for.
    """

    def __init__(self, field: str, message: str):
        self.field, self.message = field, message
        super().__init__(f"{field}: {message}")

    def __reduce__(self):       # pickled from a branch's process (spongemem.protocol.branches)
        return type(self), (self.field, self.message)


class PassThroughError(RuntimeError):
    """Two rod centrelines crossed (or came closer than the guard allows) during a run."""


def require(cond: bool, field: str, message: str) -> None:
    """Raise :class:`InputError` for ``field`` unless ``cond`` holds."""
    if not cond:
        raise InputError(field, message)


def read_toml(path, field: str) -> dict:
    """The TOML file ``path`` as a dict; a missing or unreadable file raises
    :class:`InputError` for ``field`` (the config's name in messages)."""
    import tomllib
    from pathlib import Path

    p = Path(path)
    if not p.is_file():
        raise InputError(field, f"no such file: {p}")
    try:
        return tomllib.loads(p.read_text())
    except (tomllib.TOMLDecodeError, UnicodeDecodeError) as exc:
        raise InputError(field, f"{p} is not valid TOML ({exc})") from None
