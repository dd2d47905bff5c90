% What SWI-Prolog needs to run vrdemo's rule files over rdf_db, for bench/query.py.
% vrdemo's rule language has these built in: IRI prefixes, IRIs passed through user
% predicates, Allen relations between events, `@true`, numeric literals as numbers, and `?-`
% queries that `vrdemo query` runs (here dropped: the benchmark asks its own goal).

:- use_module(library(semweb/rdf_db)).
:- use_module(library(semweb/turtle)).
:- use_module(library(semweb/rdf_cache)).
:- use_module(library(semweb/rdfs)).   % rdfs_individual_of/2 (bench/rules/shapes.dl)
:- use_module(library(aggregate)).  % known before the rules load, so that the rdf_meta
                                    % expansion reaches the goals inside aggregate_all/3

:- op(200, fy, @).  % @true, @false

:- rdf_register_prefix(knowrob, 'http://knowrob.org/kb/knowrob.owl#').
:- rdf_register_prefix(knowrob_sim, 'http://knowrob.org/kb/knowrob_sim.owl#').
:- rdf_register_prefix(vrdemo, 'http://vrdemo.org/kb/vrdemo.owl#').
:- rdf_register_prefix(vrlog, 'http://vrdemo.org/kb/log#').

% Arguments written knowrob:'X' in calls (and in clause heads) of these predicates are
% expanded to full IRIs at compile time, as vrdemo reads them.
:- rdf_meta
    event_type(r, r), acted_on(r, r), particle_type(r, r),
    in_contact(r, r, r), only_in_contact(r, r, r),
    touching(r, r, r, r, ?, ?), grasp(r, r, r, ?, ?),
    particles_leave(r, r, r, r, ?, ?), batter_may_touch(r).

term_expansion((?- _), []).

% vrdemo's rdf_has/3 answers numeric literals as numbers; rdf_db as literal(type(T, Text)).
% The rules do arithmetic on one property, vrdemo:particleCount: read it as a number.
goal_expansion(rdf_has(S, P, N), rdf_has_number(S, P, N)) :-
    nonvar(P),
    ( P = vrdemo:particleCount ; P == 'http://vrdemo.org/kb/vrdemo.owl#particleCount' ).

:- rdf_meta rdf_has_number(r, r, -).
rdf_has_number(S, P, N) :- rdf_has(S, P, Literal), literal_number(Literal, N).

% Allen relations of docs/rules.md (strict inequalities), on knowrob:startTime/endTime in
% seconds (xsd:double literals).
comp_beforeI(A, B) :- interval(A, _, A2), interval(B, B1, _), A2 < B1.
comp_duringI(A, B) :- interval(A, A1, A2), interval(B, B1, B2), B1 < A1, A2 < B2.
comp_overlapsI(A, B) :- interval(A, A1, A2), interval(B, B1, B2), A1 < B1, B1 < A2, A2 < B2.
comp_meetsI(A, B) :- interval(A, _, A2), interval(B, B1, _), A2 =:= B1.

interval(Event, Start, End) :-
    rdf_has(Event, knowrob:startTime, S), seconds(S, Start),
    rdf_has(Event, knowrob:endTime, E), seconds(E, End).

seconds(Literal, Seconds) :- literal_number(Literal, Seconds).

literal_number(literal(type(_, Lexical)), Number) :- !, lexical_number(Lexical, Number).
literal_number(literal(Lexical), Number) :- lexical_number(Lexical, Number).

lexical_number(Lexical, Number) :-
    ( number(Lexical) -> Number = Lexical ; atom_number(Lexical, Number) ).
