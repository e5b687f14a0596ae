# Copyright 2026 The wpfcbf_ros authors
#
# Licensed under the Apache License, Version 2.0 (the "License");
# you may not use this file except in compliance with the License.
# You may obtain a copy of the License at
#
#     http://www.apache.org/licenses/LICENSE-2.0
#
# Unless required by applicable law or agreed to in writing, software
# distributed under the License is distributed on an "AS IS" BASIS,
# WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express or implied.
# See the License for the specific language governing permissions and
# limitations under the License.

"""
ROS 2 parameter YAML read the way ``rcl_yaml_param_parser`` reads it, without ROS.

rcl does not load YAML into objects: it walks libyaml's events (scalars, sequence and mapping
starts and ends) through a small state machine. This module walks the same events (PyYAML's
libyaml binding where it is installed) through the same machine, so that a file means here what
it means to a node:

- **Node keys.** Keys are node names until a key that starts with ``ros__parameters``; nested
  keys join with ``/`` (``robot_1: {controller: {ros__parameters: ...}}`` is
  ``robot_1/controller``). Each name is checked with rmw's rules; ``*`` and ``**`` may stand for
  a namespace level or a node name. A key keeps the spelling it was written with:
  ``robot_1/controller`` and ``/robot_1/controller`` are two entries of the table, applied in the
  order they first appear.
- **Parameter names.** Nested mappings under ``ros__parameters`` join with ``.``.
- **Values.** A scalar's type comes from its text, not from YAML's resolver, and tags other than
  ``!!str`` are ignored: ``Y``, ``yes``, ``on``, ``true`` (and their capitalised forms) are
  true; a text that C's ``strtoll`` (base 0) reads whole is an integer (``0x1f``, ``010`` is 8);
  else one that ``strtod`` reads whole is a double (``1e3``, ``.inf``, ``nan``); anything else,
  or any quoted scalar, is a string (``null``, ``~``, ``1_000``, a date). A sequence is an array
  whose elements share one type; ``!!python/tuple``, which launch_ros writes for lists, is a
  sequence like any other. An empty sequence names a parameter but gives it no value
  (:data:`UNSET`).
- **Overwriting.** A later value replaces an earlier one of the same node key when rclpy would
  read it first: rcl keeps one slot per type and rclpy reads them in the order bool, integer,
  double, string, then the arrays likewise. So a double written over a bool stays the bool.
- **Errors** where rcl fails: an empty value, an alias, a mapping or sequence where a name is
  due, a value before ``ros__parameters``, mixed types in a sequence, an invalid node name.
"""

import ctypes
import functools
import math
import re
from typing import Any, Dict, Iterable, Iterator, List, Mapping, Optional, Tuple

import yaml

__all__ = ['KINDS', 'UNSET', 'ParameterTable', 'RclYamlError', 'kind_of', 'merge_value',
           'node_key_matches', 'parse_rule_value', 'scalar_value', 'validate_node_key']

#: The types of a parameter slot, in the order rclpy reads them.
KINDS = ('bool', 'integer', 'double', 'string',
         'bool_array', 'integer_array', 'double_array', 'string_array')

_PARAMS_KEY = 'ros__parameters'
_NODE_LEVEL, _PARAMS_LEVEL = 1, 2
_STR_TAG = 'tag:yaml.org,2002:str'
_TRUE = frozenset(('Y', 'y', 'yes', 'Yes', 'YES', 'true', 'True', 'TRUE', 'on', 'On', 'ON'))
_FALSE = frozenset(('N', 'n', 'no', 'No', 'NO', 'false', 'False', 'FALSE', 'off', 'Off', 'OFF'))
_SPECIAL_FLOATS = frozenset(f'{sign}.{word}' for sign in ('', '+', '-')
                            for word in ('inf', 'Inf', 'INF')) | {'.nan', '.NaN', '.NAN'}
_QUOTED = ("'", '"')
_NAME_MAX = 255

_Loader = getattr(yaml, 'CSafeLoader', yaml.SafeLoader)


class _Unset:
    """A parameter named without a value (an empty sequence): rclpy's PARAMETER_NOT_SET."""

    def __repr__(self) -> str:
        return 'UNSET'


#: The value of a parameter that a file names without a value.
UNSET = _Unset()


class RclYamlError(ValueError):
    """A parameter text that rcl refuses; the message says why, and where."""


class _LibC:
    """
    C's ``strtoll`` and ``strtod``, which decide rcl's numbers.

    They are looked up among the symbols the interpreter already has loaded: naming the C
    library by its file would ask ``ctypes.util.find_library``, which runs ``ldconfig`` in a
    child process.
    """

    def __init__(self) -> None:
        libc = ctypes.CDLL(None, use_errno=True)
        self.strtoll = libc.strtoll
        self.strtoll.restype = ctypes.c_longlong
        self.strtoll.argtypes = (ctypes.c_char_p, ctypes.POINTER(ctypes.c_char_p), ctypes.c_int)
        self.strtod = libc.strtod
        self.strtod.restype = ctypes.c_double
        self.strtod.argtypes = (ctypes.c_char_p, ctypes.POINTER(ctypes.c_char_p))

    def integer(self, text: bytes) -> Optional[int]:
        buffer = ctypes.create_string_buffer(text)
        end = ctypes.c_char_p()
        ctypes.set_errno(0)
        value = self.strtoll(ctypes.cast(buffer, ctypes.c_char_p), ctypes.byref(end), 0)
        return value if self._read_whole(buffer, end, len(text)) else None

    def double(self, text: bytes) -> Optional[float]:
        buffer = ctypes.create_string_buffer(text)
        end = ctypes.c_char_p()
        ctypes.set_errno(0)
        value = self.strtod(ctypes.cast(buffer, ctypes.c_char_p), ctypes.byref(end))
        return value if self._read_whole(buffer, end, len(text)) else None

    @staticmethod
    def _read_whole(buffer: Any, end: ctypes.c_char_p, length: int) -> bool:
        """Return whether the conversion stopped at the end of a non-empty buffer, in range."""
        start = ctypes.addressof(buffer)
        stop = ctypes.cast(end, ctypes.c_void_p).value
        return length > 0 and ctypes.get_errno() == 0 and stop == start + length


_libc: Optional[_LibC] = None


def _c() -> _LibC:
    global _libc  # noqa: PLW0603 (the library is loaded once, on first use)
    if _libc is None:
        _libc = _LibC()
    return _libc


def scalar_value(text: str, style: Optional[str], tag: Optional[str]) -> Tuple[str, Any]:
    """Return the ``(kind, value)`` rcl gives a scalar of this text, style and tag."""
    if tag == _STR_TAG or style in _QUOTED:
        return 'string', text
    if text in _TRUE:
        return 'bool', True
    if text in _FALSE:
        return 'bool', False
    raw = text.encode()
    integer = _c().integer(raw)
    if integer is not None:
        return 'integer', integer
    if text in _SPECIAL_FLOATS:
        magnitude = math.inf if text.lower().endswith('inf') else math.nan
        return 'double', -magnitude if text.startswith('-') else magnitude
    double = _c().double(raw)
    if double is not None:
        return 'double', double
    return 'string', text


def kind_of(value: Any) -> Optional[str]:
    """Return the slot a Python value fills (None for :data:`UNSET` or an empty list)."""
    if value is UNSET:
        return None
    if isinstance(value, (list, tuple)):
        return f'{kind_of(value[0])}_array' if value else None
    if isinstance(value, bool):
        return 'bool'
    if isinstance(value, int):
        return 'integer'
    if isinstance(value, float):
        return 'double'
    if isinstance(value, str):
        return 'string'
    raise TypeError(f'not a ROS parameter value: {value!r}')


def merge_value(current: Any, incoming: Any) -> Any:
    """
    Return what a parameter reads after rcl writes ``incoming`` over ``current``.

    rcl keeps a slot per type and overwrites only the incoming value's slot; rclpy reads the
    first slot that is set, in :data:`KINDS` order. So the incoming value shows unless a slot
    that rclpy reads earlier is set; an empty sequence changes nothing.
    """
    new, old = kind_of(incoming), kind_of(current)
    if new is None:
        return current
    if old is None or KINDS.index(new) <= KINDS.index(old):
        return list(incoming) if isinstance(incoming, tuple) else incoming
    return current


def _validate_namespace(namespace: str) -> Optional[str]:
    """Return why rmw refuses ``namespace``, or None (rmw_validate_namespace)."""
    if namespace == '/':
        return None
    if not namespace:
        return 'namespace must not be empty'
    if not namespace.startswith('/'):
        return "namespace must be absolute, it must lead with a '/'"
    if namespace.endswith('/'):
        return "namespace must not end with a '/', unless only a '/'"
    if any(not (c.isascii() and (c.isalnum() or c in '_/')) for c in namespace):
        return "namespace contains characters that are not alphanumeric, '_', or '/'"
    if '//' in namespace:
        return "namespace must not contain repeated '/'"
    if any(token[:1].isdigit() for token in namespace.split('/')):
        return 'namespace must not have a token that starts with a number'
    if len(namespace) > _NAME_MAX - 2:
        return f'namespace should not exceed {_NAME_MAX - 2} characters'
    return None


def _validate_node_name(name: str) -> Optional[str]:
    """Return why rmw refuses the node name ``name``, or None (rmw_validate_node_name)."""
    if not name:
        return 'node name must not be empty'
    if any(not (c.isascii() and (c.isalnum() or c == '_')) for c in name):
        return 'node name must only contain alphanumeric characters and underscores'
    if name[0].isdigit():
        return 'node name must not start with a number'
    if len(name) > _NAME_MAX:
        return f'node name length should not exceed {_NAME_MAX}'
    return None


def validate_node_key(key: str) -> Optional[str]:
    """Return why rcl refuses ``key`` as the node part of a parameter file, or None."""
    if key in ('/**', '/*'):
        return None
    cut = key.rfind('/')
    node = key[cut + 1:]
    reasons = []
    if cut >= 0:
        namespace = key[:cut + 1]
        absolute = namespace if namespace.startswith('/') else '/' + namespace
        start, stop = 0, absolute.find('/', 1)
        if stop < 0:
            reasons.append(_validate_namespace(absolute))
        while stop >= 0:
            part = absolute[start:stop]
            if part == '/':
                return f'{absolute} contains repeated forward slash'
            if part not in ('/**', '/*'):
                reasons.append(_validate_namespace(part))
            start, stop = stop, absolute.find('/', stop + 1)
    if node not in ('*', '**'):
        reasons.append(_validate_node_name(node))
    return next((r for r in reasons if r), None)


def node_key_matches(key: str, fqn: str) -> bool:
    """
    Return whether the node key ``key`` of a parameter file reaches the node ``fqn``.

    As rclpy matches them: the key made absolute, ``/**`` any number of levels (none
    included) and ``/*`` exactly one.
    """
    return _key_pattern(key if key.startswith('/') else '/' + key).fullmatch(fqn) is not None


@functools.lru_cache(maxsize=256)
def _key_pattern(key: str) -> 're.Pattern[str]':
    return re.compile(re.escape(key).replace(r'/\*\*', r'(?:/\w+)*').replace(r'/\*', r'/\w+'),
                      re.ASCII)


class _Parser:
    """rcl's event machine (parse_file_events, parse_key, parse_value) over one text."""

    def __init__(self, entries: Dict[str, List[List[Any]]]) -> None:
        # node key -> [[parameter name, value], ...]: rcl's rcl_params_t.
        self.entries = entries
        self.node = ''                  # the node key being read ('' before the first)
        self.index = 0                  # its parameter being read
        self.node_ns: Optional[str] = None
        self.node_count = 0
        self.param_ns: Optional[str] = None
        self.param_count = 0
        self.is_key = True
        self.is_seq = False
        self.seq_kind: Optional[str] = None
        self.seq_values: List[Any] = []
        self.level = _NODE_LEVEL
        self.depth = 0
        self.new_map = False

    @staticmethod
    def fail(message: str, event: Any) -> RclYamlError:
        return RclYamlError(f'{message} at line {event.start_mark.line + 1}')

    @staticmethod
    def _join(ns: Optional[str], count: int, name: str, sep: str) -> str:
        if count == 0 or ns is None:
            return name
        return ns + name if ns.endswith(sep) else ns + sep + name

    @staticmethod
    def _drop(ns: Optional[str], count: int, sep: str) -> Optional[str]:
        if count == 1:
            return None
        if count > 1 and ns is not None and sep in ns:
            return ns[:ns.rfind(sep)]
        return ns

    def _find_parameter(self, name: str) -> int:
        params = self.entries[self.node]
        for i, (key, _) in enumerate(params):
            if key == name:
                return i
        params.append([name, UNSET])
        return len(params) - 1

    def key(self, event: Any) -> None:
        value = event.value
        if not value:
            raise self.fail('No key', event)
        if self.level == _NODE_LEVEL:
            if not value.startswith(_PARAMS_KEY):
                self.node_ns = self._join(self.node_ns, self.node_count, value, '/')
                self.node_count += 1
                return
            if self.node_count == 0 or self.node_ns is None:
                raise self.fail(f'There are no node names before {_PARAMS_KEY}', event)
            reason = validate_node_key(self.node_ns)
            if reason:
                raise RclYamlError(f'{reason} (node {self.node_ns!r}, line '
                                   f'{event.start_mark.line + 1})')
            self.node = self.node_ns
            self.entries.setdefault(self.node, [])
            self.node_ns = self._drop(self.node_ns, self.node_count, '/')
            self.node_count -= 1
            self.level = _PARAMS_LEVEL
            return
        if self.new_map:
            self.param_ns = self.entries[self.node][self.index][0]
            self.param_count += 1
            self.new_map = False
        if self.param_ns is None:
            self.index = self._find_parameter(value)
        else:
            self.index = self._find_parameter(self.param_ns)
            self.entries[self.node][self.index][0] = f'{self.param_ns}.{value}'

    def value(self, event: Any) -> None:
        if event.style not in _QUOTED and not event.value:
            raise self.fail('No value', event)
        kind, value = scalar_value(event.value, event.style, event.tag)
        slot = self.entries[self.node][self.index]
        if not self.is_seq:
            slot[1] = merge_value(slot[1], value)
            return
        if self.seq_kind is None:
            self.seq_kind = kind
            self.seq_values = [value]
        elif self.seq_kind != kind:
            raise self.fail(f"Sequence should be of same type. Value type '{kind}' do not "
                            f'belong', event)
        else:
            self.seq_values.append(value)
        slot[1] = merge_value(slot[1], list(self.seq_values))

    def run(self, events: Iterable[Any]) -> None:
        for event in events:
            if isinstance(event, yaml.ScalarEvent):
                if self.is_key:
                    self.key(event)
                    self.is_key = False
                    continue
                if self.level < _PARAMS_LEVEL or not self.entries.get(self.node):
                    raise self.fail(f'Cannot have a value before {_PARAMS_KEY}', event)
                self.value(event)
                if not self.is_seq:
                    self.is_key = True
            elif isinstance(event, yaml.SequenceStartEvent):
                if self.is_key:
                    raise self.fail('Sequences cannot be key', event)
                if self.level < _PARAMS_LEVEL:
                    raise self.fail('Sequences can only be values and not keys in params.',
                                    event)
                self.is_seq, self.seq_kind, self.seq_values = True, None, []
            elif isinstance(event, yaml.SequenceEndEvent):
                self.is_seq, self.is_key = False, True
            elif isinstance(event, yaml.MappingStartEvent):
                self.depth += 1
                self.is_key = True
                # A parameter namespace opens, except for the mapping under ros__parameters.
                self.new_map = not (self.level == _PARAMS_LEVEL and
                                    self.depth - (self.node_count + 1) == 2)
            elif isinstance(event, yaml.MappingEndEvent):
                if self.level == _PARAMS_LEVEL:
                    if self.param_count > 0:
                        self.param_ns = self._drop(self.param_ns, self.param_count, '.')
                        self.param_count -= 1
                    else:
                        self.level -= 1
                elif self.depth == self.node_count + 1 and self.node_count > 0:
                    self.node_ns = self._drop(self.node_ns, self.node_count, '/')
                    self.node_count -= 1
                self.depth -= 1
            elif isinstance(event, yaml.AliasEvent):
                raise self.fail('Will not support aliasing', event)


def _events(text: str) -> Iterable[Any]:
    try:
        yield from yaml.parse(text, Loader=_Loader)
    except yaml.YAMLError as exc:
        mark = getattr(exc, 'problem_mark', None)
        where = f' at line {mark.line + 1}' if mark is not None else ''
        problem = getattr(exc, 'problem', None) or str(exc).splitlines()[0]
        raise RclYamlError(f'not YAML: {problem}{where}') from None


class ParameterTable(Mapping[str, Dict[str, Any]]):
    """
    The parameters of every source of a command line, kept as rcl keeps them (rcl_params_t).

    Read it as a mapping: node key (as written) -> {parameter name: value}, in the order rcl
    applies them. Sources are added in command-line order with :meth:`read_text` (a parameter
    file) and :meth:`read_rule` (a ``-p`` rule); a parameter already in the table takes a new
    value by :func:`merge_value`. An entry that a file renames (``a: 1`` then ``a: {b: 2}``) is
    kept beside the others, as rcl keeps it; the later of two entries of one name wins.
    """

    def __init__(self, blocks: Optional[Mapping[str, Mapping[str, Any]]] = None) -> None:
        self._entries: Dict[str, List[List[Any]]] = {}
        for node, values in (blocks or {}).items():
            self._entries[node] = [[name, merge_value(UNSET, value)]
                                   for name, value in values.items()]

    def read_text(self, text: str) -> None:
        """
        Add a parameter file's text, after the sources already read.

        Raises
        ------
        RclYamlError
            Where rcl refuses the text; the table is left as it was.

        """
        entries = {node: [list(entry) for entry in params]
                   for node, params in self._entries.items()}
        _Parser(entries).run(_events(text))
        self._entries = entries

    def read_rule(self, node: str, name: str, text: str) -> None:
        """Add a ``-p [node:]name:=text`` rule (``node`` is ``/**`` without a prefix)."""
        value = parse_rule_value(text)
        params = self._entries.setdefault(node, [])
        for entry in params:
            if entry[0] == name:
                entry[1] = merge_value(entry[1], value)
                return
        params.append([name, value])

    def extend(self, other: 'ParameterTable') -> None:
        """Add every entry of ``other`` after this table's, as if its sources came next."""
        for node, params in other._entries.items():
            for name, value in params:
                mine = self._entries.setdefault(node, [])
                entry = next((e for e in mine if e[0] == name), None)
                if entry is None:
                    mine.append([name, value])
                else:
                    entry[1] = merge_value(entry[1], value)

    def for_node(self, fqn: str) -> Dict[str, Any]:
        """Return what rclpy gives the node ``fqn``: every matching key's values, in order."""
        values: Dict[str, Any] = {}
        for node in self._entries:
            if node_key_matches(node, fqn):
                values.update(self[node])
        return values

    def __getitem__(self, node: str) -> Dict[str, Any]:
        return {name: value for name, value in self._entries[node]}

    def __iter__(self) -> Iterator[str]:
        return iter(self._entries)

    def __len__(self) -> int:
        return len(self._entries)

    def __repr__(self) -> str:
        return f'ParameterTable({dict(self)!r})'


def parse_rule_value(text: str) -> Any:
    """
    Return the value of a ``-p name:=value`` rule's YAML text, as rcl reads it.

    A scalar, or a flow sequence of scalars of one type; a mapping or an empty text is refused.

    Raises
    ------
    RclYamlError
        Where rcl refuses the text.

    """
    if not text:
        raise RclYamlError('empty value')
    value: Any = UNSET
    seq = False
    seq_kind = None
    values: List[Any] = []
    for event in _events(text):
        if isinstance(event, yaml.ScalarEvent):
            if event.style not in _QUOTED and not event.value:
                raise RclYamlError('No value at line 1')
            kind, item = scalar_value(event.value, event.style, event.tag)
            if not seq:
                value = merge_value(value, item)
            elif seq_kind not in (None, kind):
                raise RclYamlError(f"Sequence should be of same type. Value type '{kind}' do "
                                   f'not belong')
            else:
                if seq_kind is None:
                    values = []
                seq_kind = kind
                values.append(item)
                value = merge_value(value, list(values))
        elif isinstance(event, yaml.SequenceStartEvent):
            seq, seq_kind = True, None
        elif isinstance(event, yaml.SequenceEndEvent):
            seq = False
        elif not isinstance(event, (yaml.StreamStartEvent, yaml.StreamEndEvent,
                                    yaml.DocumentStartEvent, yaml.DocumentEndEvent)):
            raise RclYamlError('Unknown YAML event')
    return value
