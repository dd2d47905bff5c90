"""Differential tests: the same program text and queries through SWI-Prolog and vrdemo must
give the same answers in the same order (tabled answers as sets: SWI's table order is not
the order of insertion). See peer.py for how both sides print their answers."""

from __future__ import annotations

import re

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from peer import SwiPeer, vrdemo_run

pytestmark = pytest.mark.swipl


def assert_same(swi: SwiPeer, program: str, queries: list[str], as_sets: bool = False) -> None:
    expected = swi.run(program, queries)
    actual = vrdemo_run(program, queries)
    for query in queries:
        want, got = expected.get(query), actual.get(query)
        assert want is not None and got is not None
        if got[-1:] == ["budget exceeded"]:  # vrdemo ran out of steps: compare what it gave
            got = got[:-1]
            want = want[: len(got)]
        if want[-1:] == ["time limit exceeded"]:
            want = want[:-1]
            got = got[: len(want)]
        if as_sets:
            want, got = sorted(want), sorted(got)
        assert got == want, f"query {query!r} of\n{program}"


LISTS = """
rev([], []).
rev([H|T], R) :- rev(T, RT), append(RT, [H], R).
sum([], 0).
sum([X|Xs], S) :- sum(Xs, S0), S is S0 + X.
pairs(L, X-Y) :- member(X, L), member(Y, L), X @< Y.
"""
LIST_QUERIES = [
    "append(X, Y, [1,2,3])",
    "append([a], X, [a,b,c])",
    "append(X, [c], [a,b,c])",
    "member(X, [c,a,b,a])",
    "member(b, [a,b,c,b])",
    "member(z, [a,b])",
    "length([a,b,c], N)",
    "length(L, 3)",
    "length([a|T], 3)",
    "( length(L, N), N >= 2 -> true ; fail )",
    "nth0(2, [a,b,c,d], X)",
    "nth0(I, [a,b,a], a)",
    "nth0(5, [a,b], X)",
    "last([1,2,3], X)",
    "last([], X)",
    'msort([c, b, a, b, 2, 1.0, 1, "s", f(a), g(a, b), f(b)], L)',
    "msort([], L)",
    "rev([1,2,3,4], R)",
    "sum([1,2,3.5], S)",
    "findall(P, pairs([c,a,b], P), Ps)",
    "between(1, 5, X), X mod 2 =:= 0",
    "between(3, 2, X)",
    "between(1, 3, 2)",
    "X = [a|T], T = [b|U], U = []",
    "[H|T] = [1,2,3]",
    "[a, b] = [X|Y]",
    "length(L, 2), L = [x|_]",
]

NEGATION = """
bird(tweety). bird(polly). bird(pingu).
penguin(pingu).
flies(X) :- bird(X), \\+ penguin(X).
grounded(X) :- bird(X), \\+ flies(X).
classify(X, C) :- bird(X), ( penguin(X) -> C = swims ; C = flies ).
either(X) :- penguin(X) ; X = none.
first_bird(X) :- ( bird(X) -> true ; X = nobody ).
tag(X, T) :- bird(X), ( X == tweety -> T = yellow ; X == polly -> T = green ; T = other ).
"""
NEGATION_QUERIES = [
    "flies(X)",
    "grounded(X)",
    "classify(X, C)",
    "either(X)",
    "first_bird(X)",
    "tag(X, T)",
    "\\+ bird(nemo)",
    "\\+ bird(tweety)",
    "bird(X), \\+ X = polly",
    "( bird(X) ; X = extra ), X \\== polly",
    "( fail -> X = a ; X = b )",
    "( true -> X = a ; X = b )",
    "( bird(X) -> Y = X )",
    "( fail -> X = a )",
    "forall(penguin(X), bird(X))",
    "forall(bird(X), penguin(X))",
    "forall(fail, fail)",
    "\\+ \\+ X = a",
    "X = 1, ( X == 1 -> Y = one ; Y = other )",
    "not(penguin(tweety))",
]

COLLECT = """
score(ann, math, 90). score(bob, math, 72). score(ann, art, 85).
score(cat, math, 72). score(bob, art, 60). score(cat, art, 99.5).
"""
COLLECT_QUERIES = [
    "findall(S-N, score(N, S, _), L)",
    "findall(N, score(N, math, _), L)",
    "findall(X, fail, L)",
    "findall(X-Y, member(X-Y, [1-a, 2-b]), L)",
    "findall(N, score(N, _, _), [First|_])",
    "findall(f(X, Y), member(X, [1,2]), L)",
    "aggregate_all(count, score(_, math, _), C)",
    "aggregate_all(count, fail, C)",
    "aggregate_all(sum(P), score(_, math, P), S)",
    "aggregate_all(sum(P), score(_, _, P), S)",
    "aggregate_all(sum(P), fail, S)",
    "aggregate_all(max(P), score(_, _, P), M)",
    "aggregate_all(min(P), score(_, _, P), M)",
    "aggregate_all(max(P), fail, M)",
    "aggregate_all(max(P, N), score(N, math, P), M)",
    "aggregate_all(min(P, N-S), score(N, S, P), M)",
    "aggregate_all(bag(N), score(N, _, _), B)",
    "aggregate_all(set(N), score(N, _, _), B)",
    "aggregate_all(set(S-N), score(N, S, _), B)",
    "aggregate_all(bag(X), member(X, [c, a, c]), B)",
    "aggregate_all(count, member(_, [a, b]), 2)",
    "score(N, math, _), aggregate_all(count, score(N, _, _), C)",
]

ARITHMETIC_QUERIES = [
    "X is 7 / 2",
    "X is 8 / 2",
    "X is -7 / 2",
    "X is 7.0 / 2",
    "X is 7 // 2",
    "X is -7 // 2",
    "X is 7 mod -2",
    "X is -7 mod 2",
    "X is -7 rem 2",
    "X is 2 ** 3",
    "X is 2 ** -1",
    "X is 2.0 ** 3",
    "X is 2 ^ 10",
    "X is 2 ^ 100",
    "X is 10 ** 20 + 1",
    "X is 1 + 2 * 3 - 4",
    "X is (1 + 2) * 3",
    "X is 10 - 2 - 3",
    "X is - (3)",
    "X is abs(-4) + sign(-2.5)",
    "X is min(2, 3.0) + max(1, 5)",
    "X is sqrt(16)",
    "X is 0.1 + 0.2",
    "X is 1.0e10 * 1.0e10",
    "X is 1 / 3.0",
    "X is 2.5e-7 * 2",
    "X is 1.0e15",
    "X is 1.0e14",
    "X is truncate(-3.7) + floor(-3.5) + ceiling(2.1) + round(2.5)",
    "X is integer(2.5)",
    "X is float(3)",
    "X is float_integer_part(-2.5)",
    "X is 5 / 0",
    "X is 5.0 / 0",
    "X is 5 mod 0",
    "X is foo + 1",
    "X is Y + 1",
    "X is pi",
    "X is e",
    "X is 17 >> 2 + (1 << 3)",
    "X is 6 /\\ 3 + (6 \\/ 3) + (6 xor 3)",
    "1 < 2",
    "2 < 1",
    "1 =:= 1.0",
    "1 =\\= 1.0",
    "1 == 1.0",
    "1 \\== 1.0",
    "1 = 1.0",
    "2 >= 2.0",
    "3 =< 2",
    "1 + 1 =:= 2",
    "1 + 1 == 2",
    "X = 1 + 1, Y is X * 2",
    "a < 1",
    "X < 1",
    "0.5 > 1 / 3",
    "X is 3, X > 2, X < 4",
]

EQUALITY_QUERIES = [
    "X = f(Y), Y = a",
    "f(X, b) = f(a, Y)",
    "f(X, X) = f(a, b)",
    "f(X, X) = f(Y, a)",
    "a \\= b",
    "a \\= a",
    "f(X) \\= f(a)",
    "X == Y",
    "X == X",
    "X \\== Y",
    "a == 'a'",
    '"abc" == abc',
    '"abc" = "abc"',
    "X = 'Hello World', Y = 'it''s', Z = [], W = '$x'",
    'X = "a string", string(X)',
    "X = f(A, B, A), A = 1",
    "X = [1, 2.5, \"s\", a, 'B', f(x), [y]]",
    "X = f(a ; b)",
    "X = f(a ; b, c)",
    "X = [a ; b, c | T]",
    "X = f((a :- b, c)), Y = f(a :- b)",
    "X = f(\\+ a, - 1, -(1), - a, 1 - -1, a = (\\+ b))",
    "findall(Y, member(Y, [1]) ; Y = 2, L)",
    "X is 1.0e15, Y is 1.5e-7, Z is -0.0, W is 10.0 ** 20",
]

TYPE_QUERIES = [
    "atom(a)",
    'atom("a")',
    "atom(1)",
    "atom([])",
    "atom(f(x))",
    "number(1)",
    "number(1.5)",
    "number(a)",
    "integer(1)",
    "integer(1.0)",
    "float(1.0)",
    "float(1)",
    "var(X)",
    "X = 1, var(X)",
    "nonvar(a)",
    "nonvar(X)",
    "compound(f(x))",
    "compound([a])",
    "compound(a)",
    "atomic(a)",
    'atomic("s")',
    "atomic(f(x))",
    "is_list([a, b])",
    "is_list([a|_])",
    "callable(f(x))",
    "callable(a)",
    "callable(1)",
    'string("s")',
    "string(s)",
    "ground(f(a, [b]))",
    "ground(f(a, _))",
]

RECURSION = """
nat(0).
nat(N) :- nat(M), N is M + 1.
count_down(0, [0]).
count_down(N, [N|T]) :- N > 0, M is N - 1, count_down(M, T).
fib(0, 0). fib(1, 1).
fib(N, F) :- N > 1, A is N - 1, B is N - 2, fib(A, FA), fib(B, FB), F is FA + FB.
hanoi(0, _, _, _, []).
hanoi(N, A, B, C, Moves) :-
    N > 0, M is N - 1,
    hanoi(M, A, C, B, M1), hanoi(M, C, B, A, M2),
    append(M1, [A-B|M2], Moves).
parent(tom, bob). parent(bob, ann). parent(bob, pat). parent(pat, jim).
ancestor(X, Y) :- parent(X, Y).
ancestor(X, Y) :- parent(X, Z), ancestor(Z, Y).
"""
RECURSION_QUERIES = [
    "( nat(X), X > 4 -> true ; fail )",
    "count_down(5, L)",
    "fib(15, F)",
    "hanoi(3, a, b, c, M)",
    "ancestor(tom, X)",
    "ancestor(X, jim)",
    "ancestor(X, Y)",
    "findall(X-Y, ancestor(X, Y), L), length(L, N)",
]

TABLING = """
:- table path/2.
path(X, Y) :- edge(X, Y).
path(X, Y) :- path(X, Z), edge(Z, Y).
edge(a, b). edge(b, c). edge(c, a). edge(c, d). edge(d, e).

:- table even/1, odd/1.
even(0).
even(N) :- odd(M), M < 10, N is M + 1.
odd(N) :- even(M), M < 10, N is M + 1.

:- table reach/2.
reach(X, Y) :- link(X, Y).
reach(X, Y) :- link(X, Z), reach(Z, Y).
link(1, 2). link(2, 3). link(3, 1). link(3, 4).

:- table same/2.
same(X, X) :- node(X).
same(X, Y) :- same(Y, X).
node(p). node(q).

:- table dup/1.
dup(X) :- member(X, [b, a, b, c, a]).

sorted_path(X, S) :- findall(Y, path(X, Y), L), msort(L, S).

:- table mixed/1, mixed2/2.
mixed(X) :- member(X, [1, 1.0, "s", s, f(1), f(1.0), 1, s, [a], "s", f(_)]).
mixed2(X, Y) :- mixed(X), member(Y, [2.0, 2]).
"""
TABLING_QUERIES = [
    "path(a, Y)",
    "path(X, a)",
    "path(X, Y)",
    "path(e, Y)",
    "even(X)",
    "odd(X)",
    "reach(1, X)",
    "reach(X, X)",
    "same(X, Y)",
    "dup(X)",
    "sorted_path(a, S)",
    "aggregate_all(count, path(_, _), N)",
    "aggregate_all(set(Y), path(d, Y), S)",
    "mixed(X)",
    "mixed2(X, Y)",
    "mixed2(1.0, Y)",
]

TEXT = """
name('Ann Smith', "ann").
name(bob, "Bob").
name('O''Neil', "o'neil").
name('tab\\there', "line\\nbreak").
label(x, 'X'). label(y, []). label(z, '[]x').
"""
TEXT_QUERIES = [
    "name(A, S)",
    "label(K, V)",
    "atom_length('Ann Smith', N)",
    "atom_concat(abc, def, X)",
    'atom_string(X, "made")',
    "atom_string(made, S)",
    "X = 'hello'",
    "X = 'Hello'",
    "X = 'a-b'",
    "X = [], Y = '{}', Z = ';'",
    "X = f('A', b, \"C\")",
    # Written so as to read back (Neumerkel's syntax table): '/*' would start a comment.
    "X = ['/*', '/**', '*/', '//*', '\\0\\', '\\x1F\\']",
    "X = {}(1), Y = {}, Z = {a, b}",
    "X = '$VAR'(x), Y = '$VAR'(1), Z = '$VAR'('Foo')",
]

# Operator priorities: what both read, and what both reject as a priority clash.
OPERATORS = """
neg(X) :- X = (\\+ a).
conj(X) :- X = (a, b), \\+ X = c.
"""
OPERATOR_QUERIES = [
    "neg(X)",
    "conj(X)",
    "X = (a, b)",
    "X = (\\+a)",
    "X = [\\+a]",
    "X = f(\\+a)",
    "X = - a ** b",
    "X = a ^ - b",
    "X = 1 - - 1",
    "X = - - a",
    "X = 2 ** -(1)",
    "X = [:- a]",
    "X = [a :- b|c]",
    "X = f(a :- b)",
    "X = f(a ; b, c)",
    "X = (a :- b, c)",
    "X = {a :- b}",
    "X = \\+",
    "X = - (-)",
    "X = a, Y = b",
    "\\+ X = a",
    "X = 1, \\+ X = 2",
    "X = \\+a",
    "X == \\+a",
    "X = \\+ (a, b)",
    "X = \\+ \\+ a",
    "X = a = b",
    "X = (a, b) = c",
    "X = 1 < 2 < 3",
    "X = 2 ** 3 ** 4",
    "X = 2 ** - 1",
    "X = - :- a",
    "X = table a",
]

# Facts that the parser's fast paths read (plain constants; lists and compounds of them), and
# some that take the general path, read back as SWI-Prolog reads them.
FACTS = """
c(1, -2, 0, 007, 1.5, -0.0, 2.5e3, 1.0E-7, 123456789012345678901234567890).
c(a, e12, is, mod, table, 'A b, c', '', '%x', "s, t", "").
c(g(1, [a, b | c]), [], [[]], [1, [2, [3]]], p(q(r(s))), [a|[b]], f('X', "y"), z).
c(0x1F, 0'a, 'it''s', 'a\\nb', - 1, a-1, [X|T], f(X, X)).
"""
FACT_QUERIES = [
    "c(A, B, C, D, E, F, G, H, I)",
    "c(A, B, C, D, E, F, G, H, I, J)",
    "c(A, B, C, D, E, F, G, H)",
]


# ISO's control constructs: cut (opaque in call/1 and in the condition of if-then-else,
# transparent through ',' and ';'), once/1, ignore/1, call/N, catch/3 and throw/1, with the
# engine's own errors caught as ISO terms.
CONTROL = """
t(X) :- member(X, [1, 2, 3]), X > 1, !.
t(9).
first([X|_], X) :- !.
first([], none).
in_or(X) :- ( member(X, [a, b]), ! ; X = c ).
in_call(X) :- call((member(X, [1, 2]), !)) ; X = z.
in_cond(X, Y) :- ( member(X, [1, 2, 3]), ! , X > 0 -> Y = yes ; Y = no ).
in_then(X) :- ( true -> member(X, [p, q]), ! ; X = r ).
in_then(s).
in_not(X) :- member(X, [1, 2]), \\+ (member(Y, [1, 2]), !, Y > X).
in_findall(L) :- findall(X, (member(X, [1, 2, 3]), !), L).
deep_cut(X) :- a(X), !.
deep_cut(none).
a(X) :- member(X, [x, y]).
max(X, Y, X) :- X >= Y, !.
max(_, Y, Y).
safe_div(X, Y, Z) :- catch(Z is X / Y, error(E, _), Z = E).
guard(G, R) :- catch(G, Ball, R = caught(Ball)), ( var(R) -> R = ok ; true ).
throws(X) :- member(X, [1, 2, 3]), X >= 2, throw(found(X)).
retry(X) :- catch(member(X, [1, 2, 3]), _, true), X >= 2.
inner(X) :- catch(throw(a), b, X = wrong).
outer(X) :- catch(inner(X), a, X = right).
rethrow(X) :- catch(throw(first), first, throw(second)) ; X = never.
"""
CONTROL_QUERIES = [
    "t(X)",
    "first([a, b], X)",
    "first([], X)",
    "in_or(X)",
    "in_call(X)",
    "in_cond(X, Y)",
    "in_then(X)",
    "in_not(X)",
    "in_findall(L)",
    "deep_cut(X)",
    "max(3, 5, M)",
    "max(5, 3, M)",
    "member(X, [1, 2, 3]), !",
    "( member(X, [1, 2, 3]), X > 1, ! ; X = 0 )",
    "call(!), X = 1 ; X = 2",
    "once(member(X, [a, b]))",
    "ignore(member(X, [a, b]))",
    "ignore(fail)",
    "call(member, X, [a, b])",
    "call(format_like, 1) ; true",
    "G = member(X), call(G, [c, d])",
    "call(plus_one, 1, Y) ; Y = none",
    "safe_div(1, 0, Z)",
    "safe_div(1, 0.0, Z)",
    "safe_div(0.0, 0, Z)",
    "safe_div(a, 1, Z)",
    "safe_div(X, 1, Z)",
    "safe_div(7, 2, Z)",
    "guard(throw(oops), R)",
    "guard(true, R)",
    "guard(fail, R) ; R = failed",
    "catch(throws(X), found(Y), true)",
    "retry(X)",
    "catch(member(X, [1, 2]), _, true), X > 1, catch(throw(late), late, true)",
    "outer(X)",
    "catch(rethrow(X), B, true)",
    "catch(atom_length(X, 3), error(E, _), true)",
    "catch(atom_length(abc, foo), error(E, _), true)",
    "catch(atom_length(f(x), N), error(E, _), true)",
    "catch(call((fail, 1)), error(E, _), true)",
    "catch(call(1), error(E, _), true)",
    "catch(call(_), error(E, _), true)",
    "catch(undefined_here, error(existence_error(procedure, _), _), true)",
    "catch(X is foo + 1, error(E, _), true)",
    "catch(X is 1 + a, error(E, _), true)",
    "catch(X is 5 mod 0, error(E, _), true)",
    "catch(X is 2.5 mod 2, error(E, _), true)",
    "catch(throw(_), error(E, _), true)",
    "catch(msort(x, L), error(E, _), true)",
    "catch(length(L, -1), error(E, _), true)",
    "catch(length(L, a), error(E, _), true)",
    "catch(throw(f(X)), f(Y), true)",
    "X = 1, catch(throw(X), B, true)",
    "catch((X = 1, throw(t)), t, true)",
    "throw(ball)",
    "catch(throw(ball), other, true)",
]


# ISO's built-ins for terms and text, their modes and their errors (printed as ISO terms
# through catch/3 where an error is expected), against SWI-Prolog.
ISO_BUILTINS_QUERIES = [
    "functor(f(a, b), N, A)",
    "functor(abc, N, A)",
    "functor(1.5, N, A)",
    "functor([a], N, A)",
    "functor(T, f, 3)",
    "functor(T, abc, 0)",
    "functor(T, 7, 0)",
    "catch(functor(T, N, 2), error(E, _), true)",
    "catch(functor(T, f, a), error(E, _), true)",
    "catch(functor(T, f, -1), error(E, _), true)",
    "catch(functor(T, f(x), 1), error(E, _), true)",
    "catch(functor(T, 7, 1), error(E, _), true)",
    "arg(2, f(a, b, c), X)",
    "arg(N, f(a, b), X)",
    "arg(4, f(a, b), X)",
    "arg(0, f(a), X)",
    "catch(arg(x, f(a), X), error(E, _), true)",
    "catch(arg(1, atom, X), error(E, _), true)",
    "catch(arg(1, T, X), error(E, _), true)",
    "f(a) =.. L",
    "f(a, g(b)) =.. [N|Args]",
    "T =.. [g, 1, 2]",
    "T =.. [abc]",
    "T =.. [7]",
    "abc =.. L",
    "[1, 2] =.. L",
    "catch(T =.. [f(x), 1], error(E, _), true)",
    "catch(T =.. [7, 1], error(E, _), true)",
    "catch(T =.. L, error(E, _), true)",
    "catch(T =.. [], error(E, _), true)",
    "catch(T =.. [f|x], error(E, _), true)",
    "copy_term(f(X, Y, X), C)",
    "copy_term(f(X, a), f(b, Z)), var(X)",
    "atom_codes(abc, L)",
    "atom_codes(A, [0'h, 0'i])",
    'atom_codes(A, "text")',
    "atom_codes(12, L)",
    "atom_codes(abc, [0'a|T])",
    "catch(atom_codes(A, L), error(E, _), true)",
    "catch(atom_codes(A, [0'a|_]), error(E, _), true)",
    "catch(atom_codes(A, [a]), error(E, _), true)",
    "catch(atom_codes(f(x), L), error(E, _), true)",
    "atom_chars(abc, L)",
    "atom_chars(A, [x, y])",
    "atom_chars('', L)",
    "catch(atom_chars(A, [xy]), error(E, _), true)",
    "catch(atom_chars(A, [1]), error(E, _), true)",
    # A list of all codes or all characters; the first item says which (the INRIA suite's
    # atom_codes(A, [0'i, 0's, o]) and number_codes(A, [0'1, 0'2, '3']) are type errors).
    "catch(atom_codes(A, [0'i, 0's, o]), error(E, _), true)",
    "catch(atom_codes(A, [i, 0's]), error(E, _), true)",
    "catch(atom_chars(A, [0'i, s]), error(E, _), true)",
    "catch(atom_codes(A, [foo]), error(E, _), true)",
    "catch(atom_chars(A, [a, -1]), error(E, _), true)",
    "catch(number_codes(N, [0'1, 0'2, '3']), error(E, _), true)",
    "atom_codes(A, [i, s]), atom_chars(B, [0'i, 0's])",
    "number_chars(N, [0'1, 0'2]), number_codes(M, ['3', '4'])",
    "atom_codes(is, [i, s]), atom_chars(is, [0'i, 0's]), number_chars(12, [0'1, 0'2])",
    "atom_codes(abc, [0'a, X, 0'c]), atom_chars(abc, [a|T])",
    "char_code(a, C)",
    "char_code(C, 0'z)",
    "catch(char_code(ab, C), error(E, _), true)",
    "catch(char_code(C, -1), error(E, _), true)",
    "catch(char_code(C, D), error(E, _), true)",
    'number_codes(N, "42")',
    'number_codes(N, " 42")',
    'number_codes(N, "-1.5e3")',
    'number_codes(N, "0x1F")',
    "number_codes(12, L)",
    "number_codes(1.5, L)",
    'catch(number_codes(N, "abc"), error(E, _), true)',
    'catch(number_codes(N, "1a"), error(E, _), true)',
    "catch(number_codes(a, L), error(E, _), true)",
    "sub_atom(abc, B, 2, A, S)",
    "sub_atom(abc, B, L, A, S)",
    "sub_atom(abcab, B, L, A, ab)",
    "sub_atom(abc, 1, L, 0, S)",
    "sub_atom(abc, B, L, 1, S)",
    "sub_atom(abc, 4, L, A, S)",
    "catch(sub_atom(X, B, L, A, S), error(E, _), true)",
    "catch(sub_atom(abc, a, L, A, S), error(E, _), true)",
    "atom_number('12', N)",
    "atom_number('1.5e3', N)",
    "atom_number(abc, N)",
    "atom_number(A, 7)",
    "atom_number(A, 2.5)",
    "atom_number('0x1A', N)",
    "atom_number('-3', N)",
    "atomic_list_concat([a, b, 1, 2.5], A)",
    "atomic_list_concat([a, b, c], '-', A)",
    "atomic_list_concat(L, '-', 'a-b--c')",
    "atomic_list_concat([a, B, c], '-', 'a-x-c')",
    "atomic_list_concat([], '-', A)",
    "catch(atomic_list_concat(L, '', abc), error(E, _), true)",
    "catch(atomic_list_concat([a, f(x)], A), error(E, _), true)",
    "catch(atomic_list_concat(L, '-', A), error(E, _), true)",
    "sort(0, @>=, [3, 1, 2, 3], L)",
    "sort(0, @<, [c, a, b, a], L)",
    "sort(0, @>, [c, a, b, a], L)",
    "sort(0, @=<, [c, a, b, a], L)",
    "sort(1, @<, [f(2, a), f(1, b), f(2, c)], L)",
    "sort(1, @=<, [f(2, a), f(1, b), f(2, c)], L)",
    "sort(2, @>=, [f(2, a), f(1, b), f(2, c)], L)",
    "catch(sort(3, @<, [f(1, 2)], L), error(E, _), true)",
    "catch(sort(0, bad, [a], L), error(E, _), true)",
    "catch(sort(a, @<, [a], L), error(E, _), true)",
    "succ(3, X)",
    "succ(X, 4)",
    "succ(X, 0)",
    "succ(0, X)",
    "catch(succ(X, Y), error(E, _), true)",
    "catch(succ(a, Y), error(E, _), true)",
    "catch(succ(X, -1), error(E, _), true)",
    "atom_concat(X, Y, abc)",
    "atom_concat(ab, Y, abc)",
    "atom_concat(X, c, abc)",
    "atom_concat(x, y, xy)",
    "atom_concat(abc, 12, X)",
    "catch(atom_concat(X, Y, Z), error(E, _), true)",
    "atom_concat(1, Y, '12')",
    'atom_concat(ab, c, "abc")',
    "atom_concat(1, 2, 12)",
    "atom_concat(a, b, '1')",
    "catch(atom_concat(a, b, f(x)), error(E, _), true)",
    "atom_concat(X, 2, '12')",
    "atom_concat(ab, Y, xbcd)",
    "atom_concat(X, ab, abcd)",
    "atom_concat('', Y, abc)",
    "atom_concat(abc, Y, abc)",
    'atom_concat(ab, Y, "abc")',
    "catch(atom_concat(f(x), Y, abc), error(E, _), true)",
    "catch(atom_concat(X, f(x), abc), error(E, _), true)",
    "atom_length(abc, N)",
    "atom_length('', N)",
    "atom_length(123, N)",
    "atom_length(abc, 3)",
    "atom_length(abc, 4)",
    "catch(atom_length(abc, foo), error(E, _), true)",
    "catch(atom_length(abc, '4'), error(E, _), true)",
    "catch(atom_length(f(x), N), error(E, _), true)",
    "compare(O, 1, 2)",
    "compare(<, a, b)",
    "compare(=, a, b)",
    "catch(compare(foo, 1, 2), error(E, _), true)",
    "catch(compare(1, 1, 2), error(E, _), true)",
    "bagof(X, member(X, [c, a, b]), L)",
    "bagof(X, member(X, []), L)",
    "bagof(X-Y, member(X-Y, [1-a, 2-b, 1-c]), L)",
    "bagof(Y, member(X-Y, [1-a, 2-b, 1-c]), L)",
    "bagof(Y, X^member(X-Y, [1-a, 2-b, 1-c]), L)",
    "setof(X, member(X, [c, a, b, a]), L)",
    "setof(Y, member(X-Y, [2-b, 1-c, 1-a, 2-b]), L)",
    "setof(X-Y, member(X-Y, [2-b, 1-c, 1-a]), L)",
    "setof(Y, X^member(X-Y, [2-b, 1-c, 1-a, 2-b]), L)",
    'setof(X, member(X, [f(b), 1, a, "s", 2.0]), L)',
    "findall(X-L, bagof(Y, member(X-Y, [b-1, a-2, b-3]), L), R)",
    "catch(bagof(X, G, L), error(E, _), true)",
    "catch(setof(X, 1, L), error(E, _), true)",
    "once(member(X, [1, 2])), X > 0",
    "msort([b, a, c, a], L)",
    "catch(msort([a|_], L), error(E, _), true)",
    "X = f(Y), copy_term(X, Z), Z = f(1), var(Y)",
]

# Arithmetic's errors as ISO terms, and the results SWI-Prolog gives.
ARITHMETIC_ERRORS_QUERIES = [
    "catch(X is 1.0e308 * 10, error(E, _), true)",
    "catch(X is -(1.0e308) * 10, error(E, _), true)",
    "catch(X is msb(0), error(E, _), true)",
    "catch(X is msb(-1), error(E, _), true)",
    "X is msb(1000)",
    "catch(X is sin(inf), error(E, _), true)",
    "catch(X is cos(inf), error(E, _), true)",
    "catch(X is tan(inf), error(E, _), true)",
    "catch(X is 0.0 / 0, error(E, _), true)",
    "catch(X is 1 / 0.0, error(E, _), true)",
    "catch(X is 0 / 0, error(E, _), true)",
    "catch(X is log(0), error(E, _), true)",
    "catch(X is log(-1), error(E, _), true)",
    "catch(X is sqrt(-1), error(E, _), true)",
    "catch(X is asin(2), error(E, _), true)",
    "catch(X is 0.0 ** -1, error(E, _), true)",
    "catch(X is 0 ** -1, error(E, _), true)",
    "catch(X is (-8.0) ** 0.5, error(E, _), true)",
    "catch(X is exp(1000), error(E, _), true)",
    "catch(X is 10 ** 400 / 3, error(E, _), true)",
    "catch(X is float(10 ** 400), error(E, _), true)",
    "catch(X is inf - inf, error(E, _), true)",
    "catch(X is inf + 1, error(E, _), true)",
    "catch(X is foo(1), error(E, _), true)",
    "catch(X is a, error(E, _), true)",
    "catch(X is 2.5 mod 2, error(E, _), true)",
    "catch(X is 1 << 2.0, error(E, _), true)",
    "X is 1 << -1",
    "X is 16 >> -2",
    "X is [0'a] + 1",
    'X is "a" + 0',
    "X is 2 ^ 200",
    "X is 10 ** 30 * 10 ** 30",
    "X is -(7) // 2",
    "X is truncate(1.0e20)",
    "X is 2 ** 0.5",
    "X is 9 ** 2.0",
]


@pytest.mark.parametrize(
    ("program", "queries"),
    [
        pytest.param(CONTROL, CONTROL_QUERIES, id="control-cut-catch"),
        pytest.param("", ISO_BUILTINS_QUERIES, id="iso-builtins"),
        pytest.param("", ARITHMETIC_ERRORS_QUERIES, id="arithmetic-errors"),
        pytest.param(LISTS, LIST_QUERIES, id="lists"),
        pytest.param(NEGATION, NEGATION_QUERIES, id="negation-if-then-else"),
        pytest.param(COLLECT, COLLECT_QUERIES, id="findall-aggregate_all"),
        pytest.param("", ARITHMETIC_QUERIES, id="arithmetic"),
        pytest.param("", EQUALITY_QUERIES, id="unification-comparison"),
        pytest.param("", TYPE_QUERIES, id="type-tests"),
        pytest.param(RECURSION, RECURSION_QUERIES, id="recursion"),
        pytest.param(TEXT, TEXT_QUERIES, id="atoms-strings"),
        pytest.param(OPERATORS, OPERATOR_QUERIES, id="operator-priorities"),
        pytest.param(FACTS, FACT_QUERIES, id="facts"),
    ],
)
def test_hand_written_programs(swi: SwiPeer, program: str, queries: list[str]) -> None:
    assert_same(swi, program, queries)


def test_tabled_answers_as_sets(swi: SwiPeer) -> None:
    assert_same(swi, TABLING, TABLING_QUERIES, as_sets=True)


# -- generated programs ---------------------------------------------------------------------
# Random small programs: facts over a few constants, then rules p0, p1, … in which each
# rule only calls facts and earlier rules (so every query terminates in both systems). Body
# goals are placed so that negated goals, comparisons and if-then-else conditions are ground
# when they run (variables bound by an earlier positive goal), which keeps the programs in
# the fragment where Prolog's answers do not depend on variable addresses.

CONSTANTS = ["a", "b", "c", "1", "2", "3"]
NUMBERS = ["1", "2", "3"]


@st.composite
def facts(draw: st.DrawFn) -> list[str]:
    lines = []
    for name, arity in (("e", 2), ("f", 1), ("w", 2)):
        values = NUMBERS if name == "w" else CONSTANTS
        rows = draw(st.lists(st.tuples(*[st.sampled_from(values)] * arity), min_size=1, max_size=6))
        lines += [f"{name}({', '.join(row)})." for row in rows]
    return lines


BASE = [("e", 2), ("f", 1), ("w", 2)]


@st.composite
def positive_goal(draw: st.DrawFn, callable_: list[tuple[str, int]], bound: list[str]) -> str:
    name, arity = draw(st.sampled_from(callable_))
    args = []
    for _ in range(arity):
        choice = draw(st.integers(0, 5))
        if choice <= 1 and bound:
            args.append(draw(st.sampled_from(bound)))
        elif choice == 2:
            args.append(draw(st.sampled_from(CONSTANTS)))
        elif choice == 3:
            args.append("_")
        else:
            args.append(f"V{len(bound) + len(args)}")
    return f"{name}({', '.join(args)})"


def new_vars(goal: str) -> list[str]:
    return re.findall(r"\bV\d+\b", goal)


@st.composite
def check_goal(draw: st.DrawFn, bound: list[str]) -> str:
    """A goal over bound variables only: a comparison or a ground negation."""
    x = draw(st.sampled_from(bound))
    y = draw(st.sampled_from([*bound, *CONSTANTS]))
    return draw(
        st.sampled_from(
            [
                f"{x} \\== {y}",
                f"{x} == {y}",
                f"{x} @< {y}",
                f"\\+ {x} = {y}",
                f"{x} \\= {y}",
                f"( number({x}) -> {x} > 1 ; atom({x}) )",
                f"( {x} == {y} -> true ; {x} @> {y} )",
                f"{x} > 1",  # a type error when x is an atom: both must raise it alike
                f"{x} =:= {y}",
            ]
        )
    )


@st.composite
def body(draw: st.DrawFn, callable_: list[tuple[str, int]]) -> tuple[str, list[str]]:
    goals: list[str] = []
    bound: list[str] = []
    for _ in range(draw(st.integers(1, 4))):
        kind = draw(st.integers(0, 9)) if bound else 0
        if kind <= 3:
            goal = draw(positive_goal(callable_, bound))
            bound += [v for v in new_vars(goal) if v not in bound]
        elif kind <= 5:
            goal = draw(check_goal(bound))
        elif kind == 6:
            inner = draw(positive_goal(callable_, bound))
            goal = f"\\+ {inner}" if not new_vars(inner) else f"\\+ \\+ {inner}"
        elif kind == 7:
            a = draw(positive_goal(callable_, bound))
            b = draw(positive_goal(callable_, bound))
            shared = [v for v in new_vars(a) if v in new_vars(b)]
            goal = f"( {a} ; {b} )"
            bound += [v for v in shared if v not in bound]
        elif kind == 8:
            x, n = draw(st.sampled_from(bound)), len(goals)
            goal = f"findall({x}-W, w({x}, W), L{n}), length(L{n}, N{n})"
            bound.append(f"N{n}")
        else:
            x, n = draw(st.sampled_from(bound)), len(goals)
            goal = f"( w({x}, S{n}) -> R{n} is S{n} * 2 ; R{n} = 0 )"
            bound.append(f"R{n}")
        goals.append(goal)
    return ", ".join(goals), bound


@st.composite
def programs(draw: st.DrawFn) -> tuple[str, list[str]]:
    lines = draw(facts())
    callable_ = list(BASE)
    for i in range(draw(st.integers(1, 4))):
        arity = draw(st.integers(1, 2))
        for _ in range(draw(st.integers(1, 3))):
            goals, bound = draw(body(callable_))
            head_args = [draw(st.sampled_from(bound)) if bound else "x" for _ in range(arity)]
            lines.append(f"p{i}({', '.join(head_args)}) :- {goals}.")
        callable_.append((f"p{i}", arity))
    queries = []
    for _ in range(draw(st.integers(1, 4))):
        goals, _ = draw(body(callable_))
        queries.append(goals)
    for name, arity in callable_[len(BASE) :]:
        queries.append(f"{name}({', '.join(f'Q{k}' for k in range(arity))})")
    return "\n".join(lines) + "\n", list(dict.fromkeys(queries))


@settings(
    max_examples=150,
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture],
)
@given(programs())
def test_generated_programs(swi: SwiPeer, case: tuple[str, list[str]]) -> None:
    program, queries = case
    assert_same(swi, program, queries)
