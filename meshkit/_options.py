"""The one option validator of :func:`meshkit.subdivide`, :func:`meshkit.simplify`,
:func:`meshkit.remesh` and :func:`meshkit.crossval.compare`.

Each of them declares its options once, as an :class:`OptionSpec` of :class:`Option` rules
(kind, range, choices); the defaults are the public function's signature (read with
:func:`defaults`, so they are written once, and the CLI shows the same ones). Validation is
plain Python over the given values: it runs before any mesh is read and before any numba
kernel module is imported, so a bad option costs nothing.

Rules every kind shares:

- numbers are ``int``/``float`` or numpy scalars: a bool is not a number, nor is a string
  (``"0.5"``), nor ``None`` where no ``None`` is allowed;
- NaN is never in range; infinity only where an option says so (``finite=False``);
- integers may be given as integral floats (``2.0``), never as ``2.5``;
- flags are ``True``/``False`` (or numpy bools) only; choices are exact strings.

A bad option raises :class:`InvalidInputError` whose message starts with the option's shown
name (``names``: a CLI passes its flags, e.g. ``{"target_faces": "--faces"}``) and ends with
the value it got; its ``option`` attribute is the parameter name.
"""

import inspect
import math
import numbers
from dataclasses import dataclass, field

import numpy as np

from .errors import InvalidInputError

__all__ = ["Option", "OptionSpec", "OptionChecker", "defaults"]


def defaults(function):
    """Keyword defaults of ``function`` (``{name: default}``) from its signature: the one
    place a public function's defaults are written (the CLI reads them from here)."""
    return {name: p.default for name, p in inspect.signature(function).parameters.items()
            if p.default is not inspect.Parameter.empty}


def _shown(value):
    """A value as messages show it: numbers plainly (``1.5``, ``nan``), anything else by
    repr (``'0.5'``, ``True``)."""
    if isinstance(value, numbers.Real) and not isinstance(value, bool):
        return str(float(value)) if isinstance(value, float) else str(value)
    return repr(value)


def _is_bool(value):
    return isinstance(value, (bool, np.bool_))


def _as_number(value):
    """``float(value)`` for a real number (numpy scalars and 0-d arrays included); None for
    bools, strings and anything else."""
    if _is_bool(value) or isinstance(value, (str, bytes)):
        return None
    if isinstance(value, numbers.Real):
        return float(value)
    if getattr(value, "shape", None) == () and getattr(value, "dtype", None) is not None:
        if value.dtype.kind in "iuf":
            return float(value)
    return None


@dataclass(frozen=True)
class Option:
    """The rule of one option.

    Parameters
    ----------
    kind : {"int", "float", "choice", "flag", "callable"}
    low, high : float, optional
        Range bounds; ``low_open`` / ``high_open`` make them exclusive.
    finite : bool
        Refuse infinity (NaN is always refused).
    choices : tuple of str
        Allowed values of a choice.
    aliases : dict, optional
        Choice: other spellings -> canonical value (compared lower-cased, spaces as "-").
    none : bool
        ``None`` is allowed (the option is off or computed from the mesh).
    unit : str
        Appended to range messages (" degrees").

    The meaning of each option is documented once, in the public function's docstring.
    """

    kind: str
    low: float = None
    high: float = None
    low_open: bool = False
    high_open: bool = False
    finite: bool = True
    choices: tuple = ()
    aliases: dict = field(default=None, hash=False)
    none: bool = False
    unit: str = ""

    def describe(self):
        """What a valid value is, as the messages say it ("lie in (0, 1]", ...)."""
        if self.kind == "choice":
            return "be one of " + ", ".join(map(repr, self.choices))
        if self.kind == "flag":
            return "be True or False"
        if self.kind == "callable":
            return "be a callable"
        if self.kind == "int":
            if self.low == 0 and not self.low_open and self.high is None:
                return "be a non-negative integer"
            return "be an integer" + self._range_text()
        if self.low is not None and self.high is not None:
            lo, hi = "(["[not self.low_open], ")]"[not self.high_open]
            return f"lie in {lo}{_num(self.low)}, {_num(self.high)}{hi}{self.unit}"
        if self.low == 0 and self.low_open and self.high is None and self.finite:
            return "be a positive number"
        text = "be a finite number" if self.finite else "be a number"
        return text + self._range_text()

    def _range_text(self):
        parts = []
        if self.low is not None:
            parts.append(f"{'>' if self.low_open else '>='} {_num(self.low)}")
        if self.high is not None:
            parts.append(f"{'<' if self.high_open else '<='} {_num(self.high)}")
        return (" " + " and ".join(parts) + self.unit) if parts else ""

    def convert(self, value):
        """The canonical value (float, int, str, bool); ``TypeError`` when a number is not
        one (a bool, a string), ``ValueError`` when ``value`` breaks the rule otherwise."""
        if value is None:
            if self.none or self.kind == "callable":
                return None
            raise ValueError
        if self.kind == "flag":
            if not _is_bool(value):
                raise ValueError
            return bool(value)
        if self.kind == "callable":
            if not callable(value):
                raise ValueError
            return value
        if self.kind == "choice":
            if not isinstance(value, str):
                raise ValueError
            if self.aliases is not None:
                value = self.aliases.get(value.lower().replace(" ", "-"), value)
            if value not in self.choices:
                raise ValueError
            return value
        x = _as_number(value)
        if x is None:
            raise TypeError
        if math.isnan(x) or (self.finite and math.isinf(x)):
            raise ValueError
        if self.kind == "int" and not (math.isfinite(x) and x == int(x)):
            raise ValueError
        if self.low is not None and not (x > self.low if self.low_open else x >= self.low):
            raise ValueError
        if self.high is not None and not (x < self.high if self.high_open else x <= self.high):
            raise ValueError
        return int(x) if self.kind == "int" else x


def _num(x):
    return str(int(x)) if float(x).is_integer() else repr(float(x))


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


class OptionSpec:
    """The options of one public function: name -> :class:`Option`.

    Parameters
    ----------
    function : str
        Name shown for unknown options ("simplify takes no option 'x'").
    options : dict
        Parameter name -> :class:`Option`, in the order they are checked.
    """

    def __init__(self, function, options):
        self.function = function
        self.options = dict(options)

    def check(self, values, names=None):
        """Validate ``values`` (name -> value) and return them converted (ints as int,
        numbers as float, choice aliases resolved).

        Raises
        ------
        InvalidInputError
            An unknown option, or the first one (in the spec's order) that breaks its rule;
            ``.option`` is the parameter name.
        """
        checker = OptionChecker(names)
        unknown = [k for k in values if k not in self.options]
        if unknown:
            checker.fail(unknown[0], f"{self.function} takes no option {unknown[0]!r} "
                                     f"(options: {', '.join(self.options)})")
        out = {}
        for name, rule in self.options.items():
            if name not in values:
                continue
            value = values[name]
            try:
                out[name] = rule.convert(value)
            except TypeError:
                checker.bad(name, f"must {rule.describe()}, got {value!r} (a "
                                  f"{type(value).__name__}, not a number)")
            except (ValueError, OverflowError):
                checker.bad(name, f"must {rule.describe()}, got {_shown(value)}")
        return out

    def choices(self, name):
        """The allowed values of choice option ``name`` (for a CLI's ``choices=``)."""
        return list(self.options[name].choices)
