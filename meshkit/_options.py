"""Shared helpers of the option validators (``check_options`` of simplify, remesh, ...).

Every validator names a bad option by the caller's name for it (``names``: a CLI passes its
flags, e.g. ``{"target_faces": "--faces"}``) and tags the error with the parameter name, so the
CLI and :func:`meshkit.crossval.compare` refuse a value with the validator's own message.
"""

from .errors import InvalidInputError


class OptionChecker:
    """Raise :class:`InvalidInputError` for a bad option, named as the caller calls it.

    Parameters
    ----------
    names : dict or None
        Parameter name -> name to show in messages; parameters not in it show as themselves.
    """

    def __init__(self, names=None):
        self.names = names or {}

    def name(self, option):
        """The shown name of parameter ``option``."""
        return self.names.get(option, option)

    def fail(self, option, message):
        """Raise ``InvalidInputError(message)`` with ``.option = option``."""
        err = InvalidInputError(message)
        err.option = option
        raise err

    def bad(self, option, text):
        """Raise ``InvalidInputError("<name> <text>")`` with ``.option = option``."""
        self.fail(option, f"{self.name(option)} {text}")

    def number(self, option, value):
        """``float(value)``, or :meth:`bad` when it is not a number (a bool is not one)."""
        if not isinstance(value, bool):
            try:
                return float(value)
            except (TypeError, ValueError):
                pass
        self.bad(option, f"must be a number, got {value!r}")
