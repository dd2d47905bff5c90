"""Reading rule text: a tokenizer and an operator-precedence parser for Prolog syntax.

The parser produces a small syntax tree (:class:`Struct`, :class:`VarNode`, constants) in which
every compound term and variable remembers where it was written, so that later stages can
report mistakes at the right line and column. :mod:`vrdemo.logic.program` turns the tree into
clauses, directives and queries.

Supported: atoms (plain, quoted, symbolic), variables, integers (also ``0'c``, ``0x``, ``0o``,
``0b``), floats, strings, lists with ``|`` tails, ``{}``, parenthesised terms, the standard
operator table for the language's constructs, ``%`` and ``/* */`` comments, and IRIs written
``prefix:local`` or ``prefix:'Local'`` (the prefix must be known: built in or declared with
``:- prefix(Name, 'IRI').`` before use).
"""

from __future__ import annotations

import re
from bisect import bisect_right
from collections.abc import Iterator
from dataclasses import dataclass, field

from vrdemo.logic.errors import Location, RuleError
from vrdemo.logic.terms import IRI, String


@dataclass(slots=True)
class VarNode:
    name: str
    loc: Location


@dataclass(slots=True)
class Struct:
    """A compound term or an atom (``args == ()``), with the place of its name."""

    name: str
    args: tuple[Node, ...]
    loc: Location
    quoted: bool = False


Node = VarNode | Struct | int | float | String | IRI


# Operators: name -> (priority, type). Prefix and infix tables are separate, as in ISO.
INFIX: dict[str, tuple[int, str]] = {
    ":-": (1200, "xfx"),
    "-->": (1200, "xfx"),
    ";": (1100, "xfy"),
    "|": (1100, "xfy"),
    "->": (1050, "xfy"),
    "*->": (1050, "xfy"),
    ",": (1000, "xfy"),
    "=": (700, "xfx"),
    "\\=": (700, "xfx"),
    "==": (700, "xfx"),
    "\\==": (700, "xfx"),
    "@<": (700, "xfx"),
    "@>": (700, "xfx"),
    "@=<": (700, "xfx"),
    "@>=": (700, "xfx"),
    "=..": (700, "xfx"),
    "is": (700, "xfx"),
    "=:=": (700, "xfx"),
    "=\\=": (700, "xfx"),
    "<": (700, "xfx"),
    ">": (700, "xfx"),
    "=<": (700, "xfx"),
    ">=": (700, "xfx"),
    ":": (200, "xfy"),
    "+": (500, "yfx"),
    "-": (500, "yfx"),
    "/\\": (500, "yfx"),
    "\\/": (500, "yfx"),
    "xor": (500, "yfx"),
    "*": (400, "yfx"),
    "/": (400, "yfx"),
    "//": (400, "yfx"),
    "rem": (400, "yfx"),
    "mod": (400, "yfx"),
    "div": (400, "yfx"),
    "<<": (400, "yfx"),
    ">>": (400, "yfx"),
    "**": (200, "xfx"),
    "^": (200, "xfy"),
}
PREFIX: dict[str, tuple[int, str]] = {
    ":-": (1200, "fx"),
    "?-": (1200, "fx"),
    "\\+": (900, "fy"),
    "-": (200, "fy"),
    "+": (200, "fy"),
    "\\": (200, "fy"),
    "@": (200, "fy"),  # `@true`, `@false`: the JSON-style constants of computed predicates
    "table": (1150, "fx"),
}

SYMBOL_CHARS = "+-*/\\^<>=~:.?@#&$"
TOKEN_RE = re.compile(
    r"""
    (?P<ws>\s+)
  | (?P<comment>%[^\n]*)
  | (?P<block>/\*.*?\*/)
  | (?P<float>\d+\.\d+(?:[eE][+-]?\d+)?|\d+[eE][+-]?\d+)
  | (?P<int>0'(?:\\.|''|[^\\])|0x[0-9a-fA-F]+|0o[0-7]+|0b[01]+|\d+)
  | (?P<var>[A-Z_][A-Za-z0-9_]*)
  | (?P<name>[a-z][A-Za-z0-9_]*)
  | (?P<qatom>'(?:[^'\\\n]|\\.|'')*')
  | (?P<string>"(?:[^"\\\n]|\\.|"")*")
  | (?P<punct>[()\[\]{},|])
  | (?P<solo>[!;])
  | (?P<symbol>[+\-*/\\^<>=~:.?@#&$]+)
    """,
    re.VERBOSE | re.DOTALL,
)
ESCAPES = {
    "n": "\n",
    "t": "\t",
    "r": "\r",
    "a": "\a",
    "b": "\b",
    "f": "\f",
    "v": "\v",
    "0": "\0",
    "\\": "\\",
    "'": "'",
    '"': '"',
    "`": "`",
    "e": "\x1b",
    "s": " ",
}


@dataclass(slots=True)
class Token:
    kind: str  # name, qatom, var, int, float, string, punct, end, eof
    text: str
    value: object
    loc: Location
    layout_before: bool  # whitespace or comment right before this token
    functional: bool = False  # a name directly followed by "(" (a compound's functor)


@dataclass
class Prefixes:
    """The IRI prefixes a source may use: built-in ones plus `:- prefix(...)` declarations."""

    table: dict[str, str] = field(default_factory=dict)


class Lexer:
    def __init__(self, text: str, file: str) -> None:
        self.text = text
        self.file = file
        self.line_starts = [0] + [m.end() for m in re.finditer("\n", text)]

    def location(self, offset: int) -> Location:
        line = bisect_right(self.line_starts, offset) - 1  # the last line start <= offset
        return Location(self.file, line + 1, offset - self.line_starts[line] + 1, self.text)

    def offset(self, loc: Location) -> int:
        """The character offset of a location in the text."""
        return self.line_starts[loc.line - 1] + loc.column - 1

    def error(self, offset: int, message: str) -> RuleError:
        return RuleError("syntax error", message, self.location(offset))

    def tokens(self) -> Iterator[Token]:
        text, pos, layout = self.text, 0, True
        while pos < len(text):
            m = TOKEN_RE.match(text, pos)
            if m is None:
                if text.startswith("/*", pos):
                    raise self.error(pos, "unterminated block comment")
                if text[pos] in "'\"":
                    raise self.error(pos, "unterminated quoted text")
                raise self.error(pos, f"unexpected character {text[pos]!r}")
            kind = m.lastgroup or ""
            if kind == "symbol" and text.startswith("/*", pos):  # a comment without its */
                raise self.error(pos, "unterminated block comment")
            start, pos = pos, m.end()
            if kind in ("ws", "comment", "block"):
                layout = True
                continue
            yield self.make_token(kind, m.group(), start, layout)
            layout = False
        yield Token("eof", "", None, self.location(len(text)), layout)

    def make_token(self, kind: str, raw: str, start: int, layout: bool) -> Token:
        loc = self.location(start)
        nxt = self.text[start + len(raw) : start + len(raw) + 1]
        if kind == "symbol" and raw == "." and (nxt == "" or nxt.isspace() or nxt == "%"):
            return Token("end", raw, None, loc, layout)
        if kind == "symbol" and raw.endswith(".") and (nxt == "" or nxt.isspace()) and len(raw) > 1:
            raise self.error(
                start + len(raw) - 1, "put a space between an operator and the end '.'"
            )
        value: object = raw
        if kind == "int":
            value = self.integer(raw, start)
        elif kind == "float":
            value = float(raw)
        elif kind == "qatom":
            value = self.unquote(raw[1:-1], "'", start)
        elif kind == "string":
            value = String(self.unquote(raw[1:-1], '"', start))
        elif kind in ("symbol", "solo"):
            kind = "name"
        token = Token(kind, raw, value, loc, layout)
        token.functional = kind in ("name", "qatom") and nxt == "("
        return token

    def integer(self, raw: str, start: int) -> int:
        if raw.startswith("0'"):
            body = raw[2:]
            if body == "''":
                return ord("'")
            return ord(self.unquote(body, "'", start) if body.startswith("\\") else body)
        if raw[:2] in ("0x", "0o", "0b"):
            return int(raw[2:], {"0x": 16, "0o": 8, "0b": 2}[raw[:2]])
        return int(raw)

    def unquote(self, body: str, quote: str, start: int) -> str:
        out: list[str] = []
        i = 0
        while i < len(body):
            ch = body[i]
            if ch == quote and body[i + 1 : i + 2] == quote:
                out.append(quote)
                i += 2
            elif ch == "\\":
                esc = body[i + 1 : i + 2]
                if esc in ESCAPES:
                    out.append(ESCAPES[esc])
                    i += 2
                elif esc == "x":
                    m = re.match(r"x([0-9a-fA-F]+)\\?", body[i + 1 :])
                    if not m:
                        raise self.error(start + i + 1, "bad \\x escape")
                    out.append(chr(int(m.group(1), 16)))
                    i += 1 + m.end()
                elif esc == "\n":
                    i += 2
                else:
                    raise self.error(start + i + 1, f"unknown escape \\{esc}")
            else:
                out.append(ch)
                i += 1
        return "".join(out)


class Parser:
    """Reads clauses one at a time from a source text."""

    def __init__(self, text: str, file: str, prefixes: dict[str, str]) -> None:
        self.lexer = Lexer(text, file)
        self.tokens = list(self.lexer.tokens())
        self.pos = 0
        self.prefixes = prefixes
        self.in_argument = False  # parsing an argument or list element: ',' and '|' end it

    # -- token access -----------------------------------------------------------------------
    @property
    def peek(self) -> Token:
        return self.tokens[self.pos]

    def advance(self) -> Token:
        token = self.tokens[self.pos]
        self.pos += 1
        return token

    def error(self, token: Token, message: str) -> RuleError:
        return RuleError("syntax error", message, token.loc)

    def expect(self, text: str) -> Token:
        token = self.peek
        if token.text != text or token.kind not in ("punct", "name"):
            raise self.error(token, f"expected '{text}', found {describe(token)}")
        return self.advance()

    # -- clauses ----------------------------------------------------------------------------
    def clauses(self) -> Iterator[tuple[Node, str]]:
        """Each clause term of the source with its text, in order, until the end."""
        while self.peek.kind != "eof":
            first = self.peek.loc
            term = self.parse(1200)
            if self.peek.kind != "end":
                raise self.error(self.peek, f"operator expected, found {describe(self.peek)}")
            end = self.advance().loc
            yield term, self.lexer.text[self.lexer.offset(first) : self.lexer.offset(end)]

    def parse_query(self) -> Node:
        """A single goal, as typed at a prompt (a final '.' is optional)."""
        term = self.parse(1200)
        if self.peek.kind == "end":
            self.advance()
        if self.peek.kind != "eof":
            raise self.error(self.peek, f"operator expected, found {describe(self.peek)}")
        return term

    # -- terms ------------------------------------------------------------------------------
    def parse(self, max_priority: int) -> Node:
        left, left_priority = self.parse_primary(max_priority)
        return self.parse_infix(left, left_priority, max_priority)

    def parse_argument(self) -> Node:
        """An argument or a list element. ISO reads these at priority 999; SWI-Prolog also
        takes a term of a higher priority, such as ``f(a ; b)`` or ``[a :- b]``, with ','
        and '|' ending it, and so does this parser (``f(a ; b, c)`` has two arguments)."""
        outer, self.in_argument = self.in_argument, True
        try:
            return self.parse(1200)
        finally:
            self.in_argument = outer

    def parse_nested(self) -> Node:
        """A term in parentheses or braces: ',' is an operator again."""
        outer, self.in_argument = self.in_argument, False
        try:
            return self.parse(1200)
        finally:
            self.in_argument = outer

    def parse_infix(self, left: Node, left_priority: int, max_priority: int) -> Node:
        while True:
            token = self.peek
            name = token.text if token.kind in ("name", "punct") else None
            if name is None or name not in INFIX:
                return left
            if self.in_argument and name in (",", "|"):
                return left
            if token.kind == "punct" and name not in (",", "|"):
                return left
            priority, kind = INFIX[name]
            if priority > max_priority:
                return left
            left_max = priority if kind == "yfx" else priority - 1
            right_max = priority if kind == "xfy" else priority - 1
            if left_priority > left_max:
                return left
            self.advance()
            if name == "|":
                name = ";"
            right = self.parse(right_max)
            left = self.combine(name, left, right, token)
            left_priority = priority

    def combine(self, name: str, left: Node, right: Node, token: Token) -> Node:
        if name == ":" and isinstance(left, Struct) and not left.args:
            iri = self.iri(left, right, token)
            if iri is not None:
                return iri
        return Struct(name, (left, right), token.loc)

    def iri(self, prefix: Struct, local: Node, token: Token) -> IRI | None:
        if not (isinstance(local, Struct) and not local.args):
            return None
        namespace = self.prefixes.get(prefix.name)
        if namespace is None:
            raise RuleError("syntax error", f"unknown prefix '{prefix.name}'", prefix.loc)
        return IRI(namespace + local.name)

    def parse_primary(self, max_priority: int) -> tuple[Node, int]:
        token = self.advance()
        kind = token.kind
        if kind == "int" or kind == "float":
            return token.value, 0  # type: ignore[return-value]
        if kind == "string":
            return token.value, 0  # type: ignore[return-value]
        if kind == "var":
            return VarNode(token.text, token.loc), 0
        if kind == "punct":
            return self.parse_punct(token), 0
        if kind in ("name", "qatom"):
            return self.parse_name(token, max_priority)
        if kind == "end":
            raise self.error(token, "unexpected end of clause")
        raise self.error(token, "unexpected end of file")

    def parse_punct(self, token: Token) -> Node:
        text = token.text
        if text == "(":
            inner = self.parse_nested()
            self.expect(")")
            return inner
        if text == "[":
            if self.peek.text == "]" and self.peek.kind == "punct":
                self.advance()
                return self.name_term("[]", token, quoted=False)
            return self.parse_list(token)
        if text == "{":
            if self.peek.text == "}" and self.peek.kind == "punct":
                self.advance()
                return Struct("{}", (), token.loc)
            inner = self.parse_nested()
            self.expect("}")
            return Struct("{}", (inner,), token.loc)
        raise self.error(token, f"unexpected {describe(token)}")

    def parse_list(self, start: Token) -> Node:
        items = [self.parse_argument()]
        while self.peek.kind == "punct" and self.peek.text == ",":
            self.advance()
            items.append(self.parse_argument())
        tail: Node = Struct("[]", (), start.loc)
        if self.peek.kind == "punct" and self.peek.text == "|":
            self.advance()
            tail = self.parse_argument()
        self.expect("]")
        for item in reversed(items):
            tail = Struct("[|]", (item, tail), start.loc)
        return tail

    def parse_name(self, token: Token, max_priority: int) -> tuple[Node, int]:
        name = str(token.value)
        quoted = token.kind == "qatom"
        if token.functional:
            self.advance()  # "("
            args = [self.parse_argument()]
            while self.peek.kind == "punct" and self.peek.text == ",":
                self.advance()
                args.append(self.parse_argument())
            self.expect(")")
            return Struct(name, tuple(args), token.loc, quoted), 0
        nxt = self.peek
        if name == "-" and not quoted and nxt.kind in ("int", "float") and not nxt.layout_before:
            self.advance()
            return -nxt.value, 0  # type: ignore[operator]
        if not quoted and name in PREFIX and not self.starts_infix_or_end(nxt):
            priority, kind = PREFIX[name]
            if priority > max_priority:
                priority = 999
            arg_max = priority if kind == "fy" else priority - 1
            arg = self.parse(arg_max)
            return Struct(name, (arg,), token.loc), priority
        priority = INFIX.get(name, PREFIX.get(name, (0, "")))[0] if not quoted else 0
        return self.name_term(name, token, quoted), priority if priority <= max_priority else 0

    def starts_infix_or_end(self, token: Token) -> bool:
        """After a prefix operator: is this token the end of its operand (so the op is an atom)?"""
        if token.kind in ("end", "eof"):
            return True
        if token.kind == "punct":
            return token.text in (")", "]", "}", ",", "|")
        return token.kind == "name" and token.text in INFIX and token.text not in PREFIX

    def name_term(self, name: str, token: Token, quoted: bool) -> Struct:
        return Struct(name, (), token.loc, quoted)


def describe(token: Token) -> str:
    if token.kind == "eof":
        return "end of file"
    if token.kind == "end":
        return "end of clause"
    return f"'{token.text}'"
