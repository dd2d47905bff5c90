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

Operator priorities are checked as ISO and SWI-Prolog check them: an operand whose priority
is higher than its place allows (``X = \\+a``: '=' takes at most 699 on its right, '\\+' is
900) is a syntax error, "operator priority clash". Arguments and list elements are the one
leniency SWI-Prolog also has: they take terms up to 1200 (``f(a :- b)``).

Facts of plain constants take a fast path (:data:`GROUND_FACT_RE`): big fact files are
mostly such facts, and reading them token by token was most of their loading time.
"""

from __future__ import annotations

import re
from collections.abc import Generator, Iterator
from dataclasses import dataclass
from typing import Any

from vrdemo.logic.errors import Location, RuleError, Source
from vrdemo.logic.terms import CONS, DIGITS_AT_ONCE, IRI, String, Term, integer_of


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
    "=@=": (700, "xfx"),
    "\\=@=": (700, "xfx"),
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
    (?:\s++|%[^\n]*+|/\*.*?\*/)*+
    (?:
      (?P<name>[a-z][A-Za-z0-9_]*)
    | (?P<curly>\{\}(?=\())
    | (?P<punct>[()\[\]{},|])
    | (?P<var>[A-Z_][A-Za-z0-9_]*)
    | (?P<float>\d+\.\d+(?:[eE][+-]?\d+)?|\d+[eE][+-]?\d+)
    | (?P<int>0'(?:\\x[0-9a-fA-F]+\\?|\\[0-7]+\\?|\\.|''|[^\\])|0x[0-9a-fA-F]+|0o[0-7]+|0b[01]+|\d+)
    | (?P<qatom>'(?:[^'\\\n]|\\x[0-9a-fA-F]+\\?|\\[0-7]+\\?|\\.|'')*')
    | (?P<string>"(?:[^"\\\n]|\\x[0-9a-fA-F]+\\?|\\[0-7]+\\?|\\.|"")*")
    | (?P<solo>[!;])
    | (?P<end>\.(?=\s|%|\Z))
    | (?P<symbol>[+\-*/\\^<>=~:.?@#&$]+)
    | (?P<bad>.)
    | (?P<eof>\Z)
    )
    """,
    re.VERBOSE | re.DOTALL,
)
"""Layout (skipped), then one token: one alternative per kind, tried in order; ``bad`` catches
any other character and ``eof`` the end, so that every match starts where the last ended.
The layout is possessive (``*+``): backtracking into it would make a failing match at the
end of the text exponential in the length of its trailing whitespace."""

LAYOUT_RE = re.compile(r"(?:\s++|%[^\n]*+|/\*.*?\*/)*+", re.DOTALL)

# The fast path: a fact whose arguments are all plain constants, e.g. ``f(123, 'A b', 1.5).``
# or ``type(e1, knowrob:'Pouring').``, is read by two regular expressions instead of the
# tokenizer and the operator parser. Each alternative reads exactly as the general parser
# reads it, followed by ',' or ')' (quoted text only without escapes, numbers only in
# decimal); anything else, also a mistake, takes the general path and its error messages.
_NAME = r"[a-z][A-Za-z0-9_]*+"
_FACT_ARG = rf"""(?:-?\d+(?:\.\d+(?:[eE][+-]?\d+)?)?
    | {_NAME}(?::(?:{_NAME}|'[^'\\\n]*'))?
    | '[^'\\\n]*'
    | "[^"\\\n]*" )"""
GROUND_FACT_RE = re.compile(
    rf"({_NAME})\(\s*({_FACT_ARG}(?:\s*,\s*{_FACT_ARG})*)\s*\)\.(?=\s|%|\Z)", re.VERBOSE
)
_CONSTANT = rf"""(?P<float>-?\d+\.\d+(?:[eE][+-]?\d+)?)
  | (?P<int>-?\d+)
  | (?P<iri>(?P<prefix>{_NAME}):(?:(?P<local>{_NAME})|'(?P<qlocal>[^'\\\n]*)'))
  | (?P<atom>{_NAME})
  | '(?P<qatom>[^'\\\n]*)'
  | "(?P<string>[^"\\\n]*)"
"""
FACT_ARG_RE = re.compile(_CONSTANT, re.VERBOSE)
GROUND_TOKEN_RE = re.compile(
    rf"""\s*(?:
    (?P<functor>{_NAME})\(
  | {_CONSTANT}
  | (?P<nil>\[\s*\])
  | (?P<open>\[)
  | (?P<close>[)\]])
  | (?P<comma>,)
  | (?P<bar>\|)
  | (?P<end>\.(?=\s|%|\Z))
    )""",
    re.VERBOSE,
)
"""The tokens of a ground fact with compound and list arguments, for the second fast path
(:meth:`Parser.nested_ground_fact`): the constants above, ``name(``, brackets, ``,``, ``|``."""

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


NUMERIC_ESCAPE = re.compile(r"x([0-9a-fA-F]+)\\?|([0-7]+)\\?")
"""ISO's numeric escapes, after the backslash: hexadecimal ``\\x41\\`` and octal ``\\141\\``
(the closing backslash optional, as SWI-Prolog reads them)."""
OCTAL = "01234567"
OCTAL_OR_END = ("0", "1", "2", "3", "4", "5", "6", "7", "\\")

MAX_LITERAL_DIGITS = 100_000
"""The longest integer literal read (decimal digits): the default size limit of arithmetic."""


@dataclass(slots=True)
class Token:
    kind: str  # name, qatom, var, int, float, string, punct, end, eof
    text: str
    value: object
    start: int  # character offset in the source
    layout_before: bool  # whitespace or comment right before this token
    functional: bool = False  # a name directly followed by "(" (a compound's functor)


@dataclass(slots=True)
class GroundFact:
    """A fact read by the fast path: its arguments are already engine terms."""

    name: str
    args: tuple[Term, ...]
    loc: Location


class Lexer:
    def __init__(self, text: str, file: str) -> None:
        self.text = text
        self.source = Source(file, text)

    def location(self, offset: int) -> Location:
        return Location.at(self.source, offset)

    def error(self, offset: int, message: str) -> RuleError:
        return RuleError("syntax error", message, self.location(offset))

    def tokens(self, pos: int, stop_at_end: bool) -> tuple[list[Token], int]:
        """The tokens from ``pos`` to the end of the clause (``stop_at_end``) or of the text,
        and the offset after them. The last token is the clause's end or ``eof``."""
        text = self.text
        tokens: list[Token] = []
        append = tokens.append
        first = True  # the first token starts a clause: layout before it
        for m in TOKEN_RE.finditer(text, pos):
            kind = m.lastgroup or "eof"  # every alternative is a named group
            if kind == "eof":
                break
            start, end = m.span(kind)
            layout = first or start != m.start()
            first = False
            if kind == "name":  # the most frequent kinds first, made here
                raw = text[start:end]
                append(Token(kind, raw, raw, start, layout, text.startswith("(", end)))
            elif kind == "punct" or kind == "var":
                raw = text[start:end]
                append(Token(kind, raw, raw, start, layout, False))
            elif kind == "end":
                append(Token("end", ".", None, start, layout, False))
                if stop_at_end:
                    return tokens, end
            else:
                append(self.make_token(kind, text[start:end], start, end, layout))
        # The end of the text, placed right after the last token (where a missing '.'
        # belongs, as SWI-Prolog reports it), not after the layout that follows it.
        last = tokens[-1].start + len(tokens[-1].text) if tokens else len(text)
        tokens.append(Token("eof", "", None, last, last < len(text) or not tokens))
        return tokens, len(text)

    def make_token(self, kind: str, raw: str, start: int, end: int, layout: bool) -> Token:
        """A token of the less frequent kinds (names, variables and punctuation are made in
        :meth:`tokens`), or the error its text is."""
        text = self.text
        value: object = raw
        if kind == "int":
            value = self.integer(raw, start)
        elif kind == "float":
            value = float(raw)
        elif kind == "qatom":
            value = self.unquote(raw[1:-1], "'", start)
        elif kind == "string":
            value = String(self.unquote(raw[1:-1], '"', start))
        elif kind == "symbol":
            if raw.startswith("/*"):  # a comment without its */
                raise self.error(start, "unterminated block comment")
            glued_end = raw[-1] == "." and len(raw) > 1 and raw not in INFIX and raw not in PREFIX
            if glued_end and (end == len(text) or text[end].isspace()):
                raise self.error(end - 1, "put a space between an operator and the end '.'")
            kind = "name"
        elif kind == "solo" or kind == "curly":  # ``{}(X)`` is the compound of ``{X}``
            kind = "name"
        elif kind == "bad":
            if raw in "'\"":
                raise self.error(start, "unterminated quoted text")
            raise self.error(start, f"unexpected character {raw!r}")
        functional = (kind == "name" or kind == "qatom") and text.startswith("(", end)
        return Token(kind, raw, value, start, layout, functional)

    def integer(self, raw: str, start: int) -> int:
        if raw.startswith("0'"):
            body = raw[2:]
            if body == "''":
                return ord("'")
            if body == "\\\n":  # as SWI-Prolog reads it: the code of the newline
                return ord("\n")
            char = self.unquote(body, "'", start) if body.startswith("\\") else body
            if len(char) != 1:
                raise self.error(start, f"0'{body}: expected one character")
            return ord(char)
        if raw[:2] in ("0x", "0o", "0b"):
            return int(raw[2:], {"0x": 16, "0o": 8, "0b": 2}[raw[:2]])
        if len(raw) > MAX_LITERAL_DIGITS:
            raise self.error(
                start, f"an integer of {len(raw)} digits, more than {MAX_LITERAL_DIGITS}"
            )
        return integer_of(raw)

    def code_point(self, escape: re.Match[str], offset: int) -> str:
        """The character of a numeric escape (``\\x41\\``, ``\\141\\``): a Unicode scalar
        value, not a surrogate (which no text can be written in)."""
        hexadecimal = escape.group(1) is not None
        code = int(escape.group(1) if hexadecimal else escape.group(2), 16 if hexadecimal else 8)
        if code > 0x10FFFF or 0xD800 <= code <= 0xDFFF:
            raise self.error(offset, f"\\{escape.group(0)} is not the code of a character")
        return chr(code)

    def unquote(self, body: str, quote: str, start: int) -> str:
        if "\\" not in body and quote not in body:
            return body
        out: list[str] = []
        i = 0
        while i < len(body):
            ch = body[i]
            if ch == quote and body[i + 1 : i + 2] == quote:
                out.append(quote)
                i += 2
            elif ch == "\\":
                esc = body[i + 1 : i + 2]
                if esc in ESCAPES and not (esc == "0" and body[i + 2 : i + 3] in OCTAL_OR_END):
                    out.append(ESCAPES[esc])
                    i += 2
                elif esc == "x" or esc in OCTAL:
                    m = NUMERIC_ESCAPE.match(body, i + 1)
                    if not m:
                        raise self.error(start + i + 1, "bad \\x escape")
                    out.append(self.code_point(m, start + i + 1))
                    i = m.end()
                elif esc == "\n":
                    i += 2
                else:
                    raise self.error(start + i + 1, f"unknown escape \\{esc}")
            else:
                out.append(ch)
                i += 1
        return "".join(out)


ARGUMENT = (1200, "", True)  # the request for an argument or a list element (',' ends it)
NESTED = (1200, "", False)  # the request for a term in parentheses or braces
ENDS_ARGUMENT = (",", ")", "]", "|")


class Parser:
    """Reads clauses one at a time from a source text."""

    def __init__(self, text: str, file: str, prefixes: dict[str, str]) -> None:
        self.lexer = Lexer(text, file)
        self.text = text
        self.tokens: list[Token] = []
        self.pos = 0
        self.prefixes = prefixes

    # -- token access -----------------------------------------------------------------------
    @property
    def peek(self) -> Token:
        return self.tokens[self.pos]

    def advance(self) -> Token:
        token = self.tokens[self.pos]
        self.pos += 1
        return token

    def loc(self, token: Token) -> Location:
        return self.lexer.location(token.start)

    def error(self, token: Token, message: str) -> RuleError:
        return RuleError("syntax error", message, self.loc(token))

    def expect(self, text: str) -> Token:
        token = self.peek
        if token.text != text or token.kind not in ("punct", "name"):
            raise self.error(token, f"expected '{text}', found {describe(token)}")
        return self.advance()

    # -- clauses ----------------------------------------------------------------------------
    def clauses(self) -> Iterator[tuple[Node | GroundFact, int, int]]:
        """Each clause of the source in order, with the offsets of its text (without the
        final '.'): a syntax tree, or a :class:`GroundFact` for a fact of plain constants."""
        text = self.text
        size = len(text)
        pos = 0
        fact_match = GROUND_FACT_RE.match
        while True:
            match = LAYOUT_RE.match(text, pos)
            pos = match.end() if match else pos
            if pos >= size:
                return
            fact = fact_match(text, pos)
            if fact is not None:
                ground = self.ground_fact(fact)
                if ground is not None:
                    yield ground, pos, fact.end() - 1
                    pos = fact.end()
                    continue
            nested = self.nested_ground_fact(pos)
            if nested is not None:
                yield nested[0], pos, nested[1] - 1
                pos = nested[1]
                continue
            self.tokens, next_pos = self.lexer.tokens(pos, stop_at_end=True)
            self.pos = 0
            if self.peek.kind == "eof":
                return
            term = self.parse(1200)
            if self.peek.kind != "end":
                raise self.error(self.peek, f"operator expected, found {describe(self.peek)}")
            yield term, pos, self.peek.start
            pos = next_pos

    def ground_fact(self, match: re.Match[str]) -> GroundFact | None:
        """The fact of a fast-path match; None if it names an unknown prefix (the general
        parser then reports it)."""
        args: list[Term] = []
        for arg in FACT_ARG_RE.finditer(self.text, match.start(2), match.end(2)):
            value = self.constant(arg)
            if value is None:
                return None
            args.append(value)
        return GroundFact(match.group(1), tuple(args), self.lexer.location(match.start()))

    def constant(self, match: re.Match[str]) -> Term | None:
        """The term of a constant matched by ``_CONSTANT`` (None: an unknown IRI prefix, or
        an integer too long for the fast path)."""
        kind = match.lastgroup
        if kind == "int":
            digits = match.group(kind)  # a long one: the general path, with its size limit
            return int(digits) if len(digits) <= DIGITS_AT_ONCE else None
        if kind == "atom" or kind == "qatom":
            return match.group(kind)
        if kind == "string":
            return String(match.group(kind))
        if kind == "float":
            return float(match.group(kind))
        if kind == "iri":
            namespace = self.prefixes.get(match.group("prefix"))
            if namespace is None:
                return None
            local = match.group("local")
            return IRI(namespace + (local if local is not None else match.group("qlocal")))
        return None

    def nested_ground_fact(self, pos: int) -> tuple[GroundFact, int] | None:
        """A ground fact whose arguments may be lists and compounds of constants, and the
        offset after its '.'; None (the general path decides) for anything else."""
        text, match = self.text, GROUND_TOKEN_RE.match
        m = match(text, pos)
        if m is None or m.lastgroup != "functor":
            return None
        # Open terms, innermost last: [functor, or "[" for a list; items; tail after '|'].
        open_terms: list[list[Any]] = [[m.group("functor"), [], None]]
        head_at = m.start("functor")
        want_value = True
        while True:
            m = match(text, m.end())
            if m is None:
                return None
            kind = m.lastgroup
            term = open_terms[-1]
            if want_value:
                if kind == "functor":
                    open_terms.append([m.group(kind), [], None])
                    continue
                if kind == "open":
                    open_terms.append(["[", [], None])
                    continue
                value = "[]" if kind == "nil" else self.constant(m)
                if value is None:
                    return None
                if term[2] is None:
                    term[1].append(value)
                else:
                    term[2] = value
                want_value = False
            elif kind == "comma" and term[2] is None:
                want_value = True
            elif kind == "bar" and term[0] == "[" and term[2] is None:
                term[2] = True  # the next value is the tail
                want_value = True
            elif kind == "close" and (m.group(kind) == "]") == (term[0] == "["):
                open_terms.pop()
                if not open_terms:  # the head is closed: the fact's '.' must follow
                    end = match(text, m.end())
                    if end is None or end.lastgroup != "end":
                        return None
                    fact = GroundFact(term[0], tuple(term[1]), self.lexer.location(head_at))
                    return fact, end.end()
                if term[0] == "[":
                    value = "[]" if term[2] is None else term[2]
                    for item in reversed(term[1]):
                        value = (CONS, item, value)
                else:
                    value = (term[0], *term[1])
                parent = open_terms[-1]
                if parent[2] is None:
                    parent[1].append(value)
                else:
                    parent[2] = value
            else:
                return None

    def parse_query(self) -> Node:
        """A single goal, as typed at a prompt (a final '.' is optional)."""
        self.tokens, _ = self.lexer.tokens(0, stop_at_end=False)
        self.pos = 0
        term = self.parse(1200)
        if self.peek.kind == "end":
            self.advance()
        if self.peek.kind != "eof":
            raise self.error(self.peek, f"operator expected, found {describe(self.peek)}")
        return term

    # -- terms ------------------------------------------------------------------------------
    # Terms nest as deep as the text does (f(f(f(…))), a conjunction of 100,000 goals, a
    # chain of prefix operators), so the parser does not recurse in Python: each term being
    # read is a generator that yields a request for each subterm it needs (its priority
    # limit, the place that sets it, whether ',' and '|' end it) and is sent the subterm
    # back; :meth:`parse` runs them on an explicit stack.
    def parse(self, max_priority: int, within: str = "", in_argument: bool = False) -> Node:
        """A term of priority at most ``max_priority``; ``within`` names the place that sets
        the limit (the argument of which operator), for the error when a term exceeds it;
        ``in_argument``: an argument or a list element, which ',' and '|' end."""
        stack = [self.term(max_priority, within, in_argument)]
        value: Any = None
        try:
            while True:
                try:
                    request = stack[-1].send(value)
                except StopIteration as done:
                    stack.pop()
                    if not stack:
                        return done.value
                    value = done.value
                    continue
                stack.append(self.term(*request))
                value = None
        finally:
            for open_term in stack:
                open_term.close()

    def term(
        self, max_priority: int, within: str, in_argument: bool
    ) -> Generator[tuple[int, str, bool], Node, Node]:
        """One term: its primary part, then the infix operators that follow (see parse)."""
        token = self.advance()
        kind = token.kind
        priority = 0
        left: Node
        if kind == "int" or kind == "float" or kind == "string":
            left = token.value  # type: ignore[assignment]
        elif kind == "var":
            left = VarNode(token.text, self.loc(token))
        elif kind == "name" or kind == "qatom":
            name = str(token.value)
            quoted = kind == "qatom"
            nxt = self.peek
            if token.functional:
                self.advance()  # "("
                args = []
                while True:
                    arg = self.simple()
                    if arg is None:
                        arg = yield ARGUMENT
                    args.append(arg)
                    if self.peek.kind != "punct" or self.peek.text != ",":
                        break
                    self.advance()
                self.expect(")")
                left = Struct(name, tuple(args), self.loc(token), quoted)
            elif (
                name == "-"
                and not quoted
                and nxt.kind in ("int", "float")
                and not nxt.layout_before
            ):
                self.advance()
                left = -nxt.value  # type: ignore[operator]
            elif not quoted and name in PREFIX and not self.starts_infix_or_end(nxt):
                priority, op_kind = PREFIX[name]
                if priority > max_priority:  # ``X = \+a``: '=' takes at most 699 on its right
                    raise self.error(
                        token,
                        f"operator priority clash: '{name}' ({op_kind} {priority}) cannot be"
                        f" {within} (at most {max_priority}); add parentheses",
                    )
                arg_max = priority if op_kind == "fy" else priority - 1
                arg = yield (arg_max, f"the argument of '{name}'", in_argument)
                left = Struct(name, (arg,), self.loc(token))
            else:
                left = self.name_term(name, token, quoted)
                if not quoted:
                    priority = INFIX.get(name, PREFIX.get(name, (0, "")))[0]
                    priority = priority if priority <= max_priority else 0
        elif kind == "punct":
            text = token.text
            if text == "(":
                left = yield NESTED
                self.expect(")")
            elif text == "[":
                if self.peek.text == "]" and self.peek.kind == "punct":
                    self.advance()
                    left = self.name_term("[]", token, quoted=False)
                else:
                    left = yield from self.list_items(token)
            elif text == "{":
                if self.peek.text == "}" and self.peek.kind == "punct":
                    self.advance()
                    left = Struct("{}", (), self.loc(token))
                else:
                    inner = yield NESTED
                    self.expect("}")
                    left = Struct("{}", (inner,), self.loc(token))
            else:
                raise self.error(token, f"unexpected {describe(token)}")
        elif kind == "end":
            raise self.error(token, "unexpected end of clause")
        else:
            raise self.error(token, "unexpected end of file")
        while True:  # infix operators
            token = self.peek
            name = token.text if token.kind in ("name", "punct") else ""
            if name not in INFIX:
                return left
            if in_argument and name in (",", "|"):
                return left
            if token.kind == "punct" and name not in (",", "|"):
                return left
            op_priority, op_kind = INFIX[name]
            if op_priority > max_priority:
                return left
            left_max = op_priority if op_kind == "yfx" else op_priority - 1
            right_max = op_priority if op_kind == "xfy" else op_priority - 1
            if priority > left_max:
                # No enclosing term can take this operator either: their priority is at
                # least this one's, so ``X = a = b`` and ``2 ** 3 ** 4`` are mistakes.
                raise self.error(
                    token,
                    f"operator priority clash: '{name}' ({op_kind} {op_priority}) cannot take"
                    f" a left argument of priority {priority}; add parentheses",
                )
            self.advance()
            right = yield (right_max, f"the right argument of '{name}'", in_argument)
            left = self.combine(";" if name == "|" else name, left, right, token)
            priority = op_priority

    def list_items(self, start: Token) -> Generator[tuple[int, str, bool], Node, Node]:
        items = []
        while True:
            item = self.simple()
            if item is None:
                item = yield ARGUMENT
            items.append(item)
            if self.peek.kind != "punct" or self.peek.text != ",":
                break
            self.advance()
        tail: Node = Struct("[]", (), self.loc(start))
        if self.peek.kind == "punct" and self.peek.text == "|":
            self.advance()
            given = self.simple()
            tail = (yield ARGUMENT) if given is None else given
        self.expect("]")
        for item in reversed(items):
            tail = Struct("[|]", (item, tail), self.loc(start))
        return tail

    def simple(self) -> Node | None:
        """An argument or list element that is one token (a variable, a number, a string, a
        plain atom) followed by what ends it, read at once; None for anything else (the
        general path). Most arguments are such, and need no generator of their own."""
        token = self.tokens[self.pos]
        after = self.tokens[self.pos + 1] if self.pos + 1 < len(self.tokens) else token
        if after.kind != "punct" or after.text not in ENDS_ARGUMENT:
            return None
        kind = token.kind
        if kind == "var":
            self.pos += 1
            return VarNode(token.text, self.loc(token))
        if kind == "int" or kind == "float" or kind == "string":
            self.pos += 1
            return token.value  # type: ignore[return-value]
        if kind == "qatom" or (
            kind == "name" and token.text not in PREFIX and token.text not in INFIX
        ):
            self.pos += 1
            return self.name_term(str(token.value), token, kind == "qatom")
        return None

    def combine(self, name: str, left: Node, right: Node, token: Token) -> Node:
        if name == ":" and isinstance(left, Struct) and not left.args:
            iri = self.iri(left, right)
            if iri is not None:
                return iri
        return Struct(name, (left, right), self.loc(token))

    def iri(self, prefix: Struct, local: Node) -> IRI | None:
        if not (isinstance(local, Struct) and not local.args):
            return None
        namespace = self.prefixes.get(prefix.name)
        if namespace is None:
            raise RuleError("syntax error", f"unknown prefix '{prefix.name}'", prefix.loc)
        return IRI(namespace + local.name)

    def starts_infix_or_end(self, token: Token) -> bool:
        """After a prefix operator: is this token the end of its operand (so the op is an atom)?"""
        if token.kind in ("end", "eof"):
            return True
        if token.kind == "punct":
            return token.text in (")", "]", "}", ",", "|")
        return token.kind == "name" and token.text in INFIX and token.text not in PREFIX

    def name_term(self, name: str, token: Token, quoted: bool) -> Struct:
        return Struct(name, (), self.loc(token), quoted)


def describe(token: Token) -> str:
    if token.kind == "eof":
        return "end of file"
    if token.kind == "end":
        return "end of clause"
    return f"'{token.text}'"
