"""Physical units: parse unit strings, check dimensions, convert to and from SI.

Used at the I/O boundaries: profile channels are converted to SI on load
(:mod:`vib.profile`), and the wiring code checks and converts the units that FMUs declare.
Internally vib works in SI only.

Semantics follow FMI's ``<Unit>``/``<BaseUnit>``: a unit is a product of powers of the
eight base units ``kg m s A K mol cd rad`` (in that order) with a factor and an offset,
``value_SI = factor * value + offset``. Note that ``rad`` is a base unit here, as in FMI:
``rpm`` (rev/min) has the dimension ``rad.s-1`` and does **not** convert to ``Hz``
(``s-1``), and ``deg`` does not convert to ``1``.

Grammar of a unit string (whitespace around operators is ignored)::

    expression := product ('/' product)*
    product    := power (('.' | '*' | '·' | '×' | ' ') power)*
    power      := atom [['^'] integer]          e.g. m2  m^2  s-2  s^-2  s⁻²
    atom       := symbol | '1' | '(' expression ')'

A product binds tighter than ``/`` (the Modelica convention): ``J/kg.K`` is ``J/(kg.K)``,
and ``a/b/c`` is ``a/(b.c)``. A space between two symbols multiplies them (``N m``).
A symbol may carry an SI prefix (``T G M k h da d c m µ u n p``) where that makes sense:
``kN``, ``mbar``, ``µm``, ``kWh``, ``kVA``; exact symbols win over prefixed readings, so
``min`` is the minute, ``cd`` the candela, ``kt`` the knot and ``Pa`` the pascal.

Affine units (``degC``, ``degF``) keep their offset only when they stand alone. Inside a
composite (``degC/s``, ``degC2``, ``W/degC``) they mean temperature *differences* and the
offset is dropped, which is the physically meaningful reading of such units.

``VA`` (and ``kVA``) is treated as ``W``: vib does not model reactive power.
"""

from __future__ import annotations

import difflib
import math
import re
from dataclasses import dataclass
from functools import lru_cache
from typing import TYPE_CHECKING, overload

from vib.errors import UnitError

if TYPE_CHECKING:  # numpy is imported where arrays are converted: ``vib check --help`` needs none
    import numpy as np
    import numpy.typing as npt

__all__ = [
    "BASE_UNITS",
    "Unit",
    "conversion",
    "describe_dimensions",
    "known_symbols",
    "parse_unit",
    "si_unit",
]

BASE_UNITS: tuple[str, ...] = ("kg", "m", "s", "A", "K", "mol", "cd", "rad")
"""The FMI ``BaseUnit`` exponents, in this order."""

_N_BASE = len(BASE_UNITS)
_DIMLESS: tuple[int, ...] = (0,) * _N_BASE


@dataclass(frozen=True, slots=True)
class Unit:
    """A physical unit with FMI semantics: ``value_SI = factor * value + offset``.

    Parameters
    ----------
    exponents : tuple of int, length 8
        Powers of the base units ``kg m s A K mol cd rad`` (:data:`BASE_UNITS`).
    factor : float
        Multiplier to SI; finite and non-zero.
    offset : float
        Additive offset to SI (non-zero only for a stand-alone affine unit like ``degC``).
    name : str
        The text the unit was parsed from (informational; not used in conversions).
    """

    exponents: tuple[int, ...]
    factor: float = 1.0
    offset: float = 0.0
    name: str = ""

    def __post_init__(self) -> None:
        if len(self.exponents) != _N_BASE:
            msg = f"unit {self.name!r}: expected {_N_BASE} exponents, got {len(self.exponents)}"
            raise UnitError(msg)
        if not (math.isfinite(self.factor) and self.factor != 0.0):
            msg = f"unit {self.name!r}: factor must be finite and non-zero, got {self.factor!r}"
            raise UnitError(msg)
        if not math.isfinite(self.offset):
            msg = f"unit {self.name!r}: offset must be finite, got {self.offset!r}"
            raise UnitError(msg)

    @overload
    def to_si(self, values: float) -> float: ...
    @overload
    def to_si(
        self, values: npt.NDArray[np.floating] | list[float]
    ) -> npt.NDArray[np.float64]: ...
    def to_si(
        self, values: float | npt.NDArray[np.floating] | list[float]
    ) -> float | npt.NDArray[np.float64]:
        """Convert values in this unit to SI (``factor * values + offset``).

        Parameters
        ----------
        values : float or array_like
            Values in this unit.

        Returns
        -------
        float or ndarray of float64
            Values in the coherent SI unit of the same dimension; a float for a float input.
        """
        if isinstance(values, (int, float)):
            return self.factor * float(values) + self.offset
        import numpy as np

        return self.factor * np.asarray(values, dtype=np.float64) + self.offset

    @overload
    def from_si(self, values: float) -> float: ...
    @overload
    def from_si(
        self, values: npt.NDArray[np.floating] | list[float]
    ) -> npt.NDArray[np.float64]: ...
    def from_si(
        self, values: float | npt.NDArray[np.floating] | list[float]
    ) -> float | npt.NDArray[np.float64]:
        """Convert SI values to this unit (``(values - offset) / factor``).

        Parameters
        ----------
        values : float or array_like
            Values in the coherent SI unit of this unit's dimension.

        Returns
        -------
        float or ndarray of float64
            Values in this unit; a float for a float input.
        """
        if isinstance(values, (int, float)):
            return (float(values) - self.offset) / self.factor
        import numpy as np

        return (np.asarray(values, dtype=np.float64) - self.offset) / self.factor

    def is_compatible(self, other: Unit) -> bool:
        """Return whether ``other`` has the same dimension (so the two convert)."""
        return self.exponents == other.exponents

    @property
    def is_si(self) -> bool:
        """Whether values in this unit are already SI (factor 1, offset 0)."""
        return self.factor == 1.0 and self.offset == 0.0

    def __str__(self) -> str:
        return self.name or describe_dimensions(self)


def describe_dimensions(unit: Unit) -> str:
    """Return the dimension of ``unit`` as a product of base units, e.g. ``kg.m2.s-3`` for W.

    The result is itself a valid unit string (``parse_unit`` reads it back as the coherent
    SI unit). A dimensionless unit gives ``"1"``.
    """
    parts = [
        sym if exp == 1 else f"{sym}{exp}"
        for sym, exp in zip(BASE_UNITS, unit.exponents, strict=True)
        if exp != 0
    ]
    return ".".join(parts) if parts else "1"


def conversion(src: Unit, dst: Unit) -> tuple[float, float]:
    """Return ``(a, b)`` such that a value in ``dst`` is ``a * value_in_src + b``.

    Parameters
    ----------
    src, dst : Unit
        Units of the same dimension.

    Returns
    -------
    tuple of float
        Gain ``a = src.factor / dst.factor`` and offset ``b = (src.offset - dst.offset) /
        dst.factor``.

    Raises
    ------
    UnitError
        If the dimensions differ; the message names both units and their dimensions.
    """
    if not src.is_compatible(dst):
        msg = (
            f"cannot convert from '{src}' [{describe_dimensions(src)}] to "
            f"'{dst}' [{describe_dimensions(dst)}]: the dimensions differ"
        )
        raise UnitError(msg)
    a = src.factor / dst.factor
    b = (src.offset - dst.offset) / dst.factor
    return a, b


# --------------------------------------------------------------------------------------
# Symbol table


def _dims(
    kg: int = 0, m: int = 0, s: int = 0, A: int = 0, K: int = 0, mol: int = 0, cd: int = 0,
    rad: int = 0,
) -> tuple[int, ...]:  # fmt: skip
    return (kg, m, s, A, K, mol, cd, rad)


@dataclass(frozen=True, slots=True)
class _Symbol:
    exponents: tuple[int, ...]
    factor: float
    si_text: str  # the coherent SI unit written as a unit string
    prefixable: bool = False
    offset: float = 0.0


_LBF = 0.45359237 * 9.80665  # N, avoirdupois pound times standard gravity (exact)
_GAL = 231 * 0.0254**3  # m3, US liquid gallon = 231 in3 (exact)

_SYMBOLS: dict[str, _Symbol] = {
    # dimensionless
    "%": _Symbol(_DIMLESS, 0.01, "1"),
    # mass
    "kg": _Symbol(_dims(kg=1), 1.0, "kg"),
    "g": _Symbol(_dims(kg=1), 1e-3, "kg", prefixable=True),
    "t": _Symbol(_dims(kg=1), 1e3, "kg"),
    "lb": _Symbol(_dims(kg=1), 0.45359237, "kg"),
    # length
    "m": _Symbol(_dims(m=1), 1.0, "m", prefixable=True),
    "ft": _Symbol(_dims(m=1), 0.3048, "m"),
    "in": _Symbol(_dims(m=1), 0.0254, "m"),
    "NM": _Symbol(_dims(m=1), 1852.0, "m"),
    # time
    "s": _Symbol(_dims(s=1), 1.0, "s", prefixable=True),
    "min": _Symbol(_dims(s=1), 60.0, "s"),
    "h": _Symbol(_dims(s=1), 3600.0, "s"),
    # electric current, temperature, amount, luminous intensity
    "A": _Symbol(_dims(A=1), 1.0, "A", prefixable=True),
    "K": _Symbol(_dims(K=1), 1.0, "K", prefixable=True),
    "degC": _Symbol(_dims(K=1), 1.0, "K", offset=273.15),
    "degF": _Symbol(_dims(K=1), 5.0 / 9.0, "K", offset=273.15 - 32.0 * 5.0 / 9.0),
    "mol": _Symbol(_dims(mol=1), 1.0, "mol", prefixable=True),
    "cd": _Symbol(_dims(cd=1), 1.0, "cd", prefixable=True),
    # angle and rotation
    "rad": _Symbol(_dims(rad=1), 1.0, "rad", prefixable=True),
    "deg": _Symbol(_dims(rad=1), math.pi / 180.0, "rad"),
    "rev": _Symbol(_dims(rad=1), 2.0 * math.pi, "rad"),
    "rpm": _Symbol(_dims(s=-1, rad=1), 2.0 * math.pi / 60.0, "rad/s"),
    "Hz": _Symbol(_dims(s=-1), 1.0, "Hz", prefixable=True),
    # mechanics
    "N": _Symbol(_dims(kg=1, m=1, s=-2), 1.0, "N", prefixable=True),
    "lbf": _Symbol(_dims(kg=1, m=1, s=-2), _LBF, "N"),
    "J": _Symbol(_dims(kg=1, m=2, s=-2), 1.0, "J", prefixable=True),
    "Wh": _Symbol(_dims(kg=1, m=2, s=-2), 3600.0, "J", prefixable=True),
    "W": _Symbol(_dims(kg=1, m=2, s=-3), 1.0, "W", prefixable=True),
    "VA": _Symbol(_dims(kg=1, m=2, s=-3), 1.0, "W", prefixable=True),
    "hp": _Symbol(_dims(kg=1, m=2, s=-3), 550.0 * 0.3048 * _LBF, "W"),  # mechanical hp
    "Pa": _Symbol(_dims(kg=1, m=-1, s=-2), 1.0, "Pa", prefixable=True),
    "bar": _Symbol(_dims(kg=1, m=-1, s=-2), 1e5, "Pa", prefixable=True),
    "psi": _Symbol(_dims(kg=1, m=-1, s=-2), _LBF / 0.0254**2, "Pa"),
    # electrics
    "V": _Symbol(_dims(kg=1, m=2, s=-3, A=-1), 1.0, "V", prefixable=True),
    "Ohm": _Symbol(_dims(kg=1, m=2, s=-3, A=-2), 1.0, "Ohm", prefixable=True),
    # volume and flow
    "L": _Symbol(_dims(m=3), 1e-3, "m3", prefixable=True),
    "l": _Symbol(_dims(m=3), 1e-3, "m3", prefixable=True),
    "gal": _Symbol(_dims(m=3), _GAL, "m3"),
    "gpm": _Symbol(_dims(m=3, s=-1), _GAL / 60.0, "m3/s"),
    # speed
    "kt": _Symbol(_dims(m=1, s=-1), 1852.0 / 3600.0, "m/s"),
    "fpm": _Symbol(_dims(m=1, s=-1), 0.3048 / 60.0, "m/s"),
}
_ALIASES = {
    "°C": "degC",
    "°F": "degF",
    "°": "deg",
    "\u03a9": "Ohm",  # Greek capital omega
    "\u2126": "Ohm",  # ohm sign
    "knot": "kt",
}

_PREFIXES: dict[str, float] = {
    "T": 1e12, "G": 1e9, "M": 1e6, "k": 1e3, "h": 1e2, "da": 1e1, "d": 1e-1, "c": 1e-2,
    "m": 1e-3, "\u00b5": 1e-6, "\u03bc": 1e-6, "u": 1e-6, "n": 1e-9, "p": 1e-12,
}  # fmt: skip
_PREFIX_ORDER = sorted(_PREFIXES, key=len, reverse=True)  # "da" before "d"

# Common mistakes that a close-match search would not fix well.
_HINTS = {"Nm": "N.m", "kNm": "kN.m", "daNm": "daN.m", "mNm": "mN.m", "sec": "s", "kts": "kt"}


def known_symbols() -> tuple[str, ...]:
    """Return every unit symbol the parser knows (without prefixes)."""
    return tuple(sorted(set(_SYMBOLS) | set(_ALIASES)))


def _lookup(symbol: str) -> tuple[_Symbol, str] | None:
    """Return the symbol entry and the SI text for ``symbol`` (maybe prefixed)."""
    symbol = _ALIASES.get(symbol, symbol)
    entry = _SYMBOLS.get(symbol)
    if entry is not None:
        return entry, entry.si_text
    for prefix in _PREFIX_ORDER:
        if symbol.startswith(prefix) and len(symbol) > len(prefix):
            base_name = _ALIASES.get(symbol[len(prefix) :], symbol[len(prefix) :])
            base = _SYMBOLS.get(base_name)
            if base is not None and base.prefixable:
                scaled = _Symbol(base.exponents, base.factor * _PREFIXES[prefix], base.si_text)
                return scaled, base.si_text
    return None


def _suggestions(symbol: str) -> list[str]:
    if symbol in _HINTS:
        return [_HINTS[symbol]]
    candidates = list(known_symbols())
    for name, entry in _SYMBOLS.items():
        if entry.prefixable:
            candidates += [p + name for p in ("k", "M", "m", "G")]
    folded = [c for c in candidates if c.lower() == symbol.lower()]
    close = difflib.get_close_matches(symbol, candidates, n=3, cutoff=0.6)
    return list(dict.fromkeys(folded + close))[:3]


# --------------------------------------------------------------------------------------
# Tokenizer and parser

_SUPERSCRIPTS = str.maketrans("⁰¹²³⁴⁵⁶⁷⁸⁹⁻⁺", "0123456789-+")
_TOKEN = re.compile(
    r"(?P<ws>\s+)|(?P<num>[+-]?\d+(?:\.\d+)?)|(?P<sym>[A-Za-z\u00b5\u03bc\u03a9\u2126\u00b0%]+)|(?P<op>[./*·×^()])"
)
_SIMPLE = re.compile(r"^[A-Za-z]+$")


@dataclass(frozen=True, slots=True)
class _Token:
    kind: str  # "num", "sym", "op", "end"
    text: str
    pos: int
    spaced: bool  # preceded by whitespace


@dataclass(frozen=True, slots=True)
class _Node:
    exponents: tuple[int, ...]
    factor: float
    si_text: str
    offset: float = 0.0  # kept only for a bare affine atom
    bare: bool = True  # a single symbol with exponent 1


def _tokenize(text: str, source: str) -> list[_Token]:
    tokens: list[_Token] = []
    pos = 0
    spaced = False
    while pos < len(text):
        match = _TOKEN.match(text, pos)
        if match is None:
            msg = f"cannot parse unit {source!r}: unexpected character {text[pos]!r}"
            msg += f" at position {pos + 1}"
            raise UnitError(msg)
        kind = match.lastgroup or ""
        if kind == "ws":
            spaced = True
        else:
            tokens.append(_Token(kind, match.group(), pos, spaced))
            spaced = False
        pos = match.end()
    tokens.append(_Token("end", "", len(text), spaced))
    return tokens


class _Parser:
    def __init__(self, text: str) -> None:
        self.source = text
        self.tokens = _tokenize(text.translate(_SUPERSCRIPTS), text)
        self.i = 0

    def error(self, what: str, token: _Token | None = None) -> UnitError:
        token = token or self.tokens[self.i]
        where = "at the end" if token.kind == "end" else f"at position {token.pos + 1}"
        return UnitError(f"cannot parse unit {self.source!r}: {what} {where}")

    @property
    def tok(self) -> _Token:
        return self.tokens[self.i]

    def parse(self) -> _Node:
        node = self.expression()
        if self.tok.kind != "end":
            msg = f"unexpected {self.tok.text!r}"
            raise self.error(msg)
        return node

    def expression(self) -> _Node:
        node = self.product()
        while self.tok.text == "/":
            self.i += 1
            den = self.product()
            den_text = f"({den.si_text})" if "." in den.si_text or "/" in den.si_text else den.si_text
            text = node.si_text if den.si_text == "1" else f"{node.si_text}/{den_text}"
            node = _Node(
                tuple(a - b for a, b in zip(node.exponents, den.exponents, strict=True)),
                node.factor / den.factor,
                text,
                bare=False,
            )
        return node

    def _starts_operand(self) -> bool:
        return self.tok.kind == "sym" or self.tok.text == "(" or self.tok.text == "1"

    def product(self) -> _Node:
        nodes = [self.power()]
        while True:
            if self.tok.text in (".", "*", "·", "×"):
                self.i += 1
                nodes.append(self.power())
            elif self._starts_operand() and self.tok.spaced:
                nodes.append(self.power())
            elif self._starts_operand():
                msg = f"missing operator before {self.tok.text!r}"
                raise self.error(msg)
            else:
                break
        if len(nodes) == 1:
            return nodes[0]
        exps = [sum(col) for col in zip(*(n.exponents for n in nodes), strict=True)]
        factor = math.prod(n.factor for n in nodes)
        texts = [f"({n.si_text})" if "/" in n.si_text else n.si_text for n in nodes]
        texts = [t for t in texts if t != "1"] or ["1"]
        return _Node(tuple(exps), factor, ".".join(texts), bare=False)

    def power(self) -> _Node:
        node = self.atom()
        exponent: int | None = None
        if self.tok.text == "^":
            self.i += 1
            if self.tok.kind != "num":
                msg = "expected an integer exponent after '^'"
                raise self.error(msg)
            exponent = self._integer()
        elif self.tok.kind == "num" and not self.tok.spaced:
            exponent = self._integer()
        if exponent is None or exponent == 1:
            return node
        if node.si_text == "1":
            text = "1"
        elif _SIMPLE.match(node.si_text):
            text = f"{node.si_text}{exponent}"
        else:
            text = f"({node.si_text}){exponent}"
        return _Node(
            tuple(e * exponent for e in node.exponents),
            node.factor**exponent,
            text,
            bare=False,
        )

    def _integer(self) -> int:
        if not re.fullmatch(r"[+-]?\d+", self.tok.text):
            msg = f"exponent must be an integer, got {self.tok.text!r}"
            raise self.error(msg)
        value = int(self.tok.text)
        self.i += 1
        return value

    def atom(self) -> _Node:
        tok = self.tok
        if tok.text == "(":
            self.i += 1
            inner = self.expression()
            if self.tok.text != ")":
                msg = "expected ')'"
                raise self.error(msg)
            self.i += 1
            return inner
        if tok.kind == "num":
            if tok.text != "1":
                msg = f"numeric factor {tok.text!r} is not supported (only '1' may stand alone)"
                raise self.error(msg)
            self.i += 1
            return _Node(_DIMLESS, 1.0, "1", bare=False)
        if tok.kind == "sym":
            found = _lookup(tok.text)
            if found is None:
                msg = f"cannot parse unit {self.source!r}: unknown symbol {tok.text!r}"
                hints = _suggestions(tok.text)
                if hints:
                    msg += " (did you mean " + ", ".join(repr(h) for h in hints) + "?)"
                raise UnitError(msg)
            entry, si_text = found
            self.i += 1
            return _Node(entry.exponents, entry.factor, si_text, entry.offset, bare=True)
        if tok.kind == "end":
            msg = "expected a unit symbol"
            raise self.error(msg)
        msg = f"expected a unit symbol, got {tok.text!r}"
        raise self.error(msg)


@lru_cache(maxsize=1024)
def _parse(text: str) -> tuple[Unit, str]:
    stripped = text.strip()
    if stripped in ("", "1"):
        return Unit(_DIMLESS, 1.0, 0.0, stripped), "1"
    node = _Parser(stripped).parse()
    offset = node.offset if node.bare else 0.0
    return Unit(node.exponents, node.factor, offset, stripped), node.si_text


def parse_unit(text: str) -> Unit:
    """Parse a unit string (see the module docstring for the grammar and symbols).

    Parameters
    ----------
    text : str
        E.g. ``"kN.m"``, ``"rpm"``, ``"kg/(N.s)"``, ``"m/s2"``, ``"degC"``, ``""`` or ``"1"``.

    Returns
    -------
    Unit
        With ``name`` set to the stripped text.

    Raises
    ------
    UnitError
        ``cannot parse unit 'xyz': unknown symbol 'xyz' (did you mean ...?)``, or a syntax
        error with its position.
    """
    given: object = text  # untyped callers (YAML values) may pass anything
    if not isinstance(given, str):
        msg = f"cannot parse unit {given!r}: expected a string, got {type(given).__name__}"
        raise UnitError(msg)
    return _parse(text)[0]


def si_unit(unit: Unit | str) -> Unit:
    """Return the coherent SI unit of the same dimension (factor 1, offset 0).

    Its name spells the SI unit in the same structure as the original where the original
    can be parsed (``kN.m`` → ``N.m``, ``rpm`` → ``rad/s``, ``ft`` → ``m``, ``gpm`` →
    ``m3/s``, ``degC`` → ``K``, ``%`` → ``1``); otherwise it is the base-unit product of
    :func:`describe_dimensions`.
    """
    if isinstance(unit, str):
        unit = parse_unit(unit)
    try:
        parsed, text = _parse(unit.name)
    except UnitError:
        parsed, text = unit, describe_dimensions(unit)
    if parsed.exponents != unit.exponents:
        text = describe_dimensions(unit)
    return Unit(unit.exponents, 1.0, 0.0, text)
