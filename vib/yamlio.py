"""The one YAML reader of vib: manifests, system fragments, design spaces, profile sidecars.

PyYAML's safe loader with these changes, so that every YAML input of vib reads the same:

- **YAML 1.2 core scalars.** Only ``true``/``false`` (any case pattern of the spec) are
  booleans, so a component or channel named ``on``, ``off``, ``yes`` or ``no`` stays a
  string. Every float spelling of YAML 1.2 and Python is a float (``44e-2``, ``0.44e0``,
  ``4.4E-1``, ``.5``, ``1.``, ``1_000.0``; YAML 1.1 reads the first two as strings); a
  quoted ``"44e-2"`` stays a string. Integers are decimal (a leading zero does not make
  octal), ``0o17`` or ``0x1F``; dates are not converted (YAML 1.1 would make a ``date``).
- **Duplicate keys are an error**, naming both lines (YAML 1.1 loaders keep the last).
- **Line numbers for every node**: :attr:`Document.lines` maps a path of keys/indices to
  its 1-based line (the key's line for a mapping entry).
- **Resource limits** (see :data:`LIMITS`): the file size, the number of nodes after
  expanding aliases ("billion laughs"), and the nesting depth are capped with a clear
  message; recursive aliases are refused. Python tags (``!!python/object``) are refused as
  by the safe loader. Only regular files are read (a FIFO, a device or a directory is
  refused instead of blocking or reading forever).

Problems are raised as :class:`~vib.errors.ManifestError` (a list of
:class:`~vib.errors.Problem` with file and line); the profile loader re-raises them as
:class:`~vib.errors.ProfileError`.
"""

from __future__ import annotations

import os
import re
import stat
import sys
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any, BinaryIO

import yaml
from yaml.composer import ComposerError
from yaml.constructor import ConstructorError

from vib.errors import ManifestError, Problem

__all__ = ["LIMITS", "Document", "Limit", "limit", "load_file", "open_regular", "parse", "read_file"]


@dataclass(frozen=True, slots=True)
class Limit:
    """A resource limit: its default and the environment variable that overrides it."""

    default: int
    env: str | None
    what: str


#: The documented limits of the YAML reader (README "Limits").
LIMITS: Mapping[str, Limit] = {
    "bytes": Limit(10 * 1024 * 1024, "VIB_YAML_MAX_BYTES", "bytes in one YAML file"),
    "nodes": Limit(100_000, "VIB_YAML_MAX_NODES", "YAML nodes in one document, aliases expanded"),
    # fixed: PyYAML composes recursively, so a deeper limit would meet Python's recursion limit
    "depth": Limit(200, None, "levels of nesting in one YAML document"),
}


def limit(name: str) -> int:
    """Return the value of limit ``name`` of :data:`LIMITS` (its env variable, if set, wins).

    Raises
    ------
    ManifestError
        If the environment variable is not a positive integer.
    """
    spec = LIMITS[name]
    if spec.env is None or not os.environ.get(spec.env, "").strip():
        return spec.default
    text = os.environ[spec.env].strip()
    try:
        value = int(text.replace("_", ""))
    except ValueError:
        value = 0
    if value <= 0:
        msg = f"environment variable {spec.env} must be a positive integer (got {text!r})"
        raise ManifestError([Problem(msg)])
    return value


@dataclass(frozen=True, slots=True)
class Document:
    """A parsed YAML document: the data and the line of every node.

    Attributes
    ----------
    data
        Python objects (dict, list, str, int, float, bool, None); aliases are shared objects.
    lines
        ``(key or index, ...) -> 1-based line`` for every node, aliases expanded; ``()`` is
        the document.
    """

    data: Any
    lines: Mapping[tuple[Any, ...], int]


# ---------------------------------------------------------------------------------------
# Reading files


_KINDS = (
    (stat.S_ISDIR, "a directory"),
    (stat.S_ISFIFO, "a FIFO (named pipe)"),
    (stat.S_ISCHR, "a character device"),
    (stat.S_ISBLK, "a block device"),
    (stat.S_ISSOCK, "a socket"),
)


def not_regular(mode: int) -> str | None:
    """Describe a file mode that is not a regular file ("a directory", ...), else None."""
    if stat.S_ISREG(mode):
        return None
    for test, name in _KINDS:
        if test(mode):
            return name
    return "not a regular file"


def open_regular(path: str | Path, *, max_bytes: int | None = None, what: str = "file") -> BinaryIO:
    """Open a regular file for binary reading, refusing other kinds of files and large ones.

    The file is opened non-blocking and checked with ``fstat`` before anything is read, so
    a FIFO neither blocks nor is read, and ``/dev/zero`` is not read forever.

    Raises
    ------
    ManifestError
        One problem naming the file: not found, not a regular file, too large, unreadable.
    """
    path = Path(path)
    try:
        fd = os.open(path, os.O_RDONLY | os.O_NONBLOCK | getattr(os, "O_CLOEXEC", 0))
    except FileNotFoundError:
        raise ManifestError([Problem(f"{what} not found", path=str(path))]) from None
    except IsADirectoryError:
        raise ManifestError([Problem(f"is a directory, expected a regular {what}", path=str(path))]) from None
    except OSError as e:
        raise ManifestError([Problem(f"cannot read {what}: {e.strerror or e}", path=str(path))]) from e
    try:
        _check_regular(fd, path, max_bytes, what)
        os.set_blocking(fd, True)
        return os.fdopen(fd, "rb")
    except BaseException:
        os.close(fd)
        raise


def _check_regular(fd: int, path: Path, max_bytes: int | None, what: str) -> None:
    info = os.fstat(fd)
    kind = not_regular(info.st_mode)
    if kind is not None:
        msg = f"is {kind}, expected a regular {what}"
        raise ManifestError([Problem(msg, path=str(path))])
    if max_bytes is not None and info.st_size > max_bytes:
        raise ManifestError([Problem(_too_big(info.st_size, max_bytes), path=str(path))])


def read_file(path: str | Path, *, max_bytes: int | None = None, what: str = "file") -> bytes:
    """Read a regular file's bytes (see :func:`open_regular`), at most ``max_bytes`` of them.

    Raises
    ------
    ManifestError
        One problem naming the file: not found, not a regular file, too large, unreadable.
    """
    path = Path(path)
    with open_regular(path, max_bytes=max_bytes, what=what) as f:
        try:
            raw = f.read() if max_bytes is None else f.read(max_bytes + 1)
        except OSError as e:
            raise ManifestError([Problem(f"cannot read {what}: {e.strerror or e}", path=str(path))]) from e
    if max_bytes is not None and len(raw) > max_bytes:  # grew while reading
        raise ManifestError([Problem(_too_big(len(raw), max_bytes), path=str(path))])
    return raw


def _too_big(size: int, max_bytes: int) -> str:
    return (
        f"file is {size} bytes, more than the limit of {max_bytes} bytes for a YAML file "
        f"(set {LIMITS['bytes'].env} to raise it)"
    )


def load_file(path: str | Path) -> Document:
    """Read and parse a YAML file (UTF-8, at most ``limit('bytes')`` bytes).

    Raises
    ------
    ManifestError
        The file cannot be read, is not UTF-8, is not valid YAML, exceeds a limit, or has
        duplicate keys (all duplicates are listed).
    """
    path = Path(path)
    raw = read_file(path, max_bytes=limit("bytes"))
    try:
        text = raw.decode("utf-8-sig")
    except UnicodeDecodeError as e:
        line = raw[: e.start].count(b"\n") + 1
        msg = f"cannot read file: not UTF-8 text (byte {e.start})"
        raise ManifestError([Problem(msg, path=str(path), line=line)]) from e
    return parse(text, path)


# ---------------------------------------------------------------------------------------
# Scalars: the YAML 1.2 core schema (with Python's digit separators)

_DIGITS = r"[0-9](?:_?[0-9])*"
_EXP = r"[eE][-+]?[0-9]+"
_FLOAT = re.compile(
    rf"""^(?:[-+]?(?:(?:{_DIGITS})?\.{_DIGITS}(?:{_EXP})?   # .5  1.5  1.5e-3
                  |{_DIGITS}\.(?:{_EXP})?                   # 1.  1.e3
                  |{_DIGITS}{_EXP}                          # 44e-2
                  |\.(?:inf|Inf|INF))
          |\.(?:nan|NaN|NAN))$""",
    re.VERBOSE,
)
_INT = re.compile(rf"^(?:[-+]?{_DIGITS}|0o[0-7](?:_?[0-7])*|0x[0-9a-fA-F](?:_?[0-9a-fA-F])*)$")
_BOOL = re.compile(r"^(?:true|True|TRUE|false|False|FALSE)$")
_INT_TAG = "tag:yaml.org,2002:int"
_FLOAT_TAG = "tag:yaml.org,2002:float"
_BOOL_TAG = "tag:yaml.org,2002:bool"
_DROPPED = {_INT_TAG, _FLOAT_TAG, _BOOL_TAG, "tag:yaml.org,2002:timestamp", "tag:yaml.org,2002:value"}


def _max_int_digits() -> int:
    get = getattr(sys, "get_int_max_str_digits", None)
    limit_ = int(get()) if get is not None else 0
    return limit_ if limit_ > 0 else 4300


class _Loader(yaml.SafeLoader):
    """SafeLoader with YAML 1.2 core scalars, a depth cap and a composed-node cap."""

    def __init__(self, stream: str, max_depth: int, max_nodes: int) -> None:
        super().__init__(stream)
        self._depth = 0
        self._composed = 0
        self._max_depth = max_depth
        self._max_nodes = max_nodes

    def compose_node(self, parent: Any, index: Any) -> Any:
        self._depth += 1
        try:
            if self._depth > self._max_depth:
                mark = self.peek_event().start_mark  # type: ignore[no-untyped-call]
                msg = f"nesting deeper than {self._max_depth} levels (the limit for a YAML document)"
                raise ComposerError(None, None, msg, mark)
            if not self.check_event(yaml.AliasEvent):
                self._composed += 1
                if self._composed > self._max_nodes:
                    mark = self.peek_event().start_mark  # type: ignore[no-untyped-call]
                    raise ComposerError(None, None, _nodes_message(self._max_nodes), mark)
            return super().compose_node(parent, index)
        finally:
            self._depth -= 1

    def construct_yaml_int(self, node: Any) -> int:
        text = str(self.construct_scalar(node))
        if not _INT.match(text):
            raise ConstructorError(None, None, f"{text!r} is not an integer", node.start_mark)
        text = text.replace("_", "")
        sign = -1 if text.startswith("-") else 1
        text = text.lstrip("+-")
        if text.startswith("0o"):
            if len(text) - 2 > _max_int_digits():
                raise ConstructorError(None, None, _long_int(len(text) - 2, "octal"), node.start_mark)
            return sign * int(text, 0)
        if text.startswith("0x"):
            if len(text) - 2 > _max_int_digits() * 5 // 6:  # 16**n vs 10**digits
                raise ConstructorError(None, None, _long_int(len(text) - 2, "hex"), node.start_mark)
            return sign * int(text, 0)
        if len(text) > _max_int_digits():
            raise ConstructorError(None, None, _long_int(len(text), "decimal"), node.start_mark)
        return sign * int(text, 10)

    def construct_yaml_bool(self, node: Any) -> bool:
        text = str(self.construct_scalar(node))
        if not _BOOL.match(text):
            msg = f"{text!r} is not a boolean (YAML 1.2: true or false)"
            raise ConstructorError(None, None, msg, node.start_mark)
        return text.lower() == "true"

    def construct_yaml_float(self, node: Any) -> float:
        text = str(self.construct_scalar(node))
        if not _FLOAT.match(text) and not _INT.match(text):
            msg = f"{text!r} is not a number"
            raise ConstructorError(None, None, msg, node.start_mark)
        if _INT.match(text) and not text.lower().startswith(("0o", "0x")):
            return float(self.construct_yaml_int(node))
        return float(super().construct_yaml_float(node))

    def construct_yaml_timestamp(self, node: Any) -> Any:
        text = str(self.construct_scalar(node))
        try:
            return super().construct_yaml_timestamp(node)
        except (ValueError, TypeError, AttributeError):
            msg = f"{text!r} is not a timestamp"
            raise ConstructorError(None, None, msg, node.start_mark) from None


_Loader.yaml_implicit_resolvers = {
    first: [(tag, regexp) for tag, regexp in resolvers if tag not in _DROPPED]
    for first, resolvers in yaml.SafeLoader.yaml_implicit_resolvers.items()
}
_Loader.add_implicit_resolver(_BOOL_TAG, _BOOL, list("tTfF"))
_Loader.add_implicit_resolver(_INT_TAG, _INT, list("-+0123456789"))
_Loader.add_implicit_resolver(_FLOAT_TAG, _FLOAT, list("-+0123456789."))
_Loader.add_constructor(_INT_TAG, _Loader.construct_yaml_int)
_Loader.add_constructor(_BOOL_TAG, _Loader.construct_yaml_bool)
_Loader.add_constructor(_FLOAT_TAG, _Loader.construct_yaml_float)
_Loader.add_constructor("tag:yaml.org,2002:timestamp", _Loader.construct_yaml_timestamp)


def _long_int(digits: int, kind: str) -> str:
    return f"integer with {digits} {kind} digits is too long (at most {_max_int_digits()} digits)"


def _nodes_message(max_nodes: int) -> str:
    return (
        f"more than {max_nodes} nodes, counting each alias as a copy of its anchor "
        f"(set {LIMITS['nodes'].env} to raise the limit)"
    )


# ---------------------------------------------------------------------------------------
# Parsing


def parse(text: str, path: str | Path, *, first_line: int = 1) -> Document:
    """Parse one YAML document.

    Parameters
    ----------
    text
        The YAML text.
    path
        The file named in problems.
    first_line
        The file line of the text's first line (a YAML block embedded in another file).

    Raises
    ------
    ManifestError
        Invalid YAML (with the line), a limit exceeded, or duplicate keys (every one, each
        at its second occurrence, naming the first).
    """
    file = str(path)
    max_nodes, max_depth = limit("nodes"), limit("depth")
    fast = _parse_libyaml(text, file, first_line, max_nodes, max_depth)
    if fast is not None:
        return fast
    loader = _Loader(text, max_depth, max_nodes)
    try:
        try:
            root = loader.get_single_node()
            if root is None:
                return Document(None, {})
            problems = _check_tree(root, file, first_line, max_nodes, max_depth)
            if problems:
                raise ManifestError(problems)
            lines = dict(_line_map(root, first_line))
            try:
                data = loader.construct_document(root)
            except (ValueError, TypeError, KeyError, AttributeError, OverflowError) as e:
                # an explicit tag PyYAML cannot build (e.g. '!!binary' of a number)
                msg = f"invalid YAML: cannot construct a value ({e})"
                raise ManifestError([Problem(msg, path=file)]) from e
        finally:
            loader.dispose()
    except yaml.YAMLError as e:
        mark = getattr(e, "problem_mark", None)
        line = mark.line + first_line if mark is not None else None
        reason = getattr(e, "problem", None) or str(e)
        context = getattr(e, "context", None)
        if context and reason.startswith("but "):  # "but found another document"
            reason = f"{context}, {reason}"
        raise ManifestError([Problem(f"invalid YAML: {reason}", path=file, line=line)]) from e
    except RecursionError:  # a guard: the depth limit keeps the composer well inside the stack
        msg = f"invalid YAML: nesting too deep for Python's recursion limit ({sys.getrecursionlimit()})"
        raise ManifestError([Problem(msg, path=file)]) from None
    return Document(data, lines)


def _parse_libyaml(text: str, file: str, first_line: int, max_nodes: int, max_depth: int) -> Document | None:
    """The document as libyaml (PyYAML's C parser and composer, some 30x faster than the
    pure-Python ones) reads it, with :class:`_Loader`'s tags and constructors, or None for
    anything but a clean document: a problem (a YAML error, a limit, a duplicate key, ...)
    is then found again by the pure-Python path, which words it as it always has.

    libyaml composes recursively in C, without Python's recursion limit: the nesting depth
    and node count are first checked on its event stream (no recursion); deeper documents
    go to the pure-Python path, which refuses them."""
    if _CLoader is None or _NON_PRINTABLE.search(text) or "\t" in text or "?" in text or _BLOCK_COMMENT.search(text):
        # characters the pure-Python reader refuses; what libyaml takes where PyYAML's
        # scanner refuses it (a tab in a plain scalar, '?' inside a flow collection, a
        # comment right after a block scalar's '|' or '>'): the pure-Python path decides
        return None
    try:
        events = _CLoader(text)
        try:
            depth = composed = 0
            while (event := events.get_event()) is not None:
                if isinstance(event, yaml.CollectionEndEvent):
                    depth -= 1
                elif isinstance(event, yaml.NodeEvent):
                    if depth + 1 > max_depth:
                        return None
                    if not isinstance(event, yaml.AliasEvent):
                        composed += 1
                        if composed > max_nodes:
                            return None
                    if isinstance(event, yaml.CollectionStartEvent):
                        depth += 1
        finally:
            events.dispose()
        composer = _CLoader(text)
        try:
            root = composer.get_single_node()
        finally:
            composer.dispose()
        if not isinstance(root, yaml.CollectionNode):  # empty or one scalar (its line can differ)
            return None
        if _check_tree(root, file, first_line, max_nodes, max_depth):
            return None
        lines = dict(_line_map(root, first_line))
        data = _Loader("", max_depth, max_nodes).construct_document(root)
    except (yaml.YAMLError, ValueError, TypeError, KeyError, AttributeError, OverflowError, RecursionError):
        return None
    return Document(data, lines)


_NON_PRINTABLE = yaml.reader.Reader.NON_PRINTABLE
_BLOCK_COMMENT = re.compile(r"[|>][-+0-9]*#")
if yaml.__with_libyaml__:
    from yaml._yaml import CParser

    class _CComposer(CParser, yaml.resolver.Resolver):
        """libyaml's parser and composer with :class:`_Loader`'s implicit tags."""

        yaml_implicit_resolvers = _Loader.yaml_implicit_resolvers
        yaml_path_resolvers = _Loader.yaml_path_resolvers

        def __init__(self, stream: str) -> None:
            CParser.__init__(self, stream)
            yaml.resolver.Resolver.__init__(self)

    _CLoader: type[Any] | None = _CComposer
else:  # PyYAML built without libyaml: the pure-Python path only
    _CLoader = None


def _check_tree(root: yaml.Node, file: str, first_line: int, max_nodes: int, max_depth: int) -> list[Problem]:
    """Count nodes and depth with aliases expanded (iteratively), refuse cycles, find duplicates.

    Every distinct node is visited once: its expanded size and height are computed from its
    children's, so a "billion laughs" document costs as many steps as it has distinct nodes.
    """
    size: dict[int, int] = {}
    height: dict[int, int] = {}
    on_path: set[int] = set()
    problems: list[Problem] = []
    stack: list[tuple[yaml.Node, bool, tuple[Any, ...]]] = [(root, False, ())]
    while stack:
        node, done, path = stack.pop()
        key = id(node)
        children = _children(node)
        if done:
            on_path.discard(key)
            size[key] = 1 + sum(size[id(c)] for c in children)
            height[key] = 1 + max((height[id(c)] for c in children), default=0)
            if size[key] > max_nodes:
                return [Problem(f"invalid YAML: {_nodes_message(max_nodes)}", path=file,
                                line=node.start_mark.line + first_line)]
            if height[key] > max_depth:
                msg = (f"invalid YAML: nesting deeper than {max_depth} levels with aliases expanded "
                       "(the limit for a YAML document)")
                return [Problem(msg, path=file, line=node.start_mark.line + first_line)]
            continue
        if key in size:
            continue
        on_path.add(key)
        stack.append((node, True, path))
        if isinstance(node, yaml.MappingNode):
            problems += _duplicates(node, path, file, first_line)
        for child, child_path in _labelled(node, path):
            if id(child) in on_path:
                msg = "invalid YAML: recursive alias (a node that contains itself)"
                return [Problem(msg, path=file, line=child.start_mark.line + first_line)]
            if id(child) not in size:
                stack.append((child, False, child_path))
    return problems


def _children(node: yaml.Node) -> list[yaml.Node]:
    if isinstance(node, yaml.MappingNode):
        return [n for pair in node.value for n in pair]
    if isinstance(node, yaml.SequenceNode):
        return list(node.value)
    return []


def _labelled(node: yaml.Node, path: tuple[Any, ...]) -> list[tuple[yaml.Node, tuple[Any, ...]]]:
    if isinstance(node, yaml.MappingNode):
        return [(n, (*path, key.value)) for key, value in node.value for n in (key, value)]
    if isinstance(node, yaml.SequenceNode):
        return [(n, (*path, i)) for i, n in enumerate(node.value)]
    return []


def _dotted(path: tuple[Any, ...]) -> str:
    return ".".join(str(p) for p in path)


def _duplicates(node: yaml.MappingNode, path: tuple[Any, ...], file: str, first_line: int) -> list[Problem]:
    seen: dict[tuple[str, str], int] = {}
    problems = []
    for key, _value in node.value:
        line = key.start_mark.line + first_line
        if not isinstance(key, yaml.ScalarNode):  # '[a, b]: c' or '? {a: 1}': no name to look up
            kind = "a list" if isinstance(key, yaml.SequenceNode) else "a mapping"
            where = f" in {_dotted(path)}" if path else ""
            problems.append(Problem(f"invalid YAML: a key{where} is {kind}; keys are names or numbers",
                                    path=file, line=line))
            continue
        ident = (key.tag, key.value)
        if ident in seen:
            where = f" in {_dotted(path)}" if path else ""
            problems.append(Problem(f"duplicate key '{key.value}'{where} (first at line {seen[ident]})",
                                    path=file, line=line))
        else:
            seen[ident] = line
    return problems


def _line_map(node: yaml.Node, first_line: int) -> list[tuple[tuple[Any, ...], int]]:
    """(path, line) for every node, aliases expanded (bounded by :func:`_check_tree`)."""
    out: list[tuple[tuple[Any, ...], int]] = []
    stack: list[tuple[yaml.Node, tuple[Any, ...], int]] = [(node, (), node.start_mark.line + first_line)]
    while stack:
        current, path, line = stack.pop()
        out.append((path, line))
        if isinstance(current, yaml.MappingNode):
            for key, value in reversed(current.value):
                stack.append((value, (*path, key.value), key.start_mark.line + first_line))
        elif isinstance(current, yaml.SequenceNode):
            for i in reversed(range(len(current.value))):
                item = current.value[i]
                stack.append((item, (*path, i), item.start_mark.line + first_line))
    return out

