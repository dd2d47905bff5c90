% A NEEM's narrative checked by the rules of KnowRob 2's NEEM validation
% (knowrob/knowrob, src/utility/neem_validation.pl), in plain SWI-Prolog: KnowRob itself
% needs MongoDB and ROS, which this machine has not.
%
%   swipl -q -g main -t halt neem_validation.pl -- NEEM/triples.json
%
% The triples are read as KnowRob's load_json_rdf/1 reads them: JSON documents, one after
% another until the end of the stream, with json_read_dict/2; an array holds triples; a
% string is an IRI or a literal, a number a number. KnowRob's model predicates are stated
% over the stored triples (src/model/DUL.pl, SOMA.pl): is_action is a type at or below
% dul:Action, has_role(P, R) is R dul:classifies P, object_localization is
% soma:hasLocalization; types follow the rdfs:subClassOf triples of the NEEM. Prints one line
% per rule, "rule count", then the first offenders; exits 1 when a rule finds any.

:- use_module(library(http/json)).
:- dynamic triple/3.
:- table subclass/2.

iri(dul, 'http://www.ontologydesignpatterns.org/ont/dul/DUL.owl#').
iri(soma, 'http://www.ease-crc.org/ont/SOMA.owl#').
iri(rdf, 'http://www.w3.org/1999/02/22-rdf-syntax-ns#').
iri(rdfs, 'http://www.w3.org/2000/01/rdf-schema#').

name(Prefix:Local, IRI) :- iri(Prefix, Base), atom_concat(Base, Local, IRI).

main :-
    current_prolog_flag(argv, [File|_]),
    setup_call_cleanup(open(File, read, Stream), documents(Stream), close(Stream)),
    aggregate_all(count, triple(_, _, _), Triples),
    format("triples ~d~n", [Triples]),
    findall(Rule-Found, (rule(Rule), findall(X, offender(Rule, X), Xs), sort(Xs, Found)), Results),
    forall(member(Rule-Found, Results), report(Rule, Found)),
    forall(member(Kind, [action, event, physical_object]),
           ( aggregate_all(count, X, instance(Kind, X), N), format("~w ~d~n", [Kind, N]) )),
    (   member(_-[_|_], Results) -> halt(1) ; true ).

documents(Stream) :- at_end_of_stream(Stream), !.
documents(Stream) :- json_read_dict(Stream, Document), add(Document), documents(Stream).

add(List) :- is_list(List), !, forall(member(Item, List), add(Item)).
add(Dict) :-
    get_dict(s, Dict, S0), get_dict(p, Dict, P0), get_dict(o, Dict, O0),
    atom_string(S, S0), atom_string(P, P0), value(O0, O),
    assertz(triple(S, P, O)).

value(String, Atom) :- string(String), !, atom_string(Atom, String).
value(Other, Other).

has(S, Property, O) :- name(Property, P), triple(S, P, O).

subclass(C, C).
subclass(C, D) :- name(rdfs:subClassOf, P), triple(C, P, E), subclass(E, D).

has_type(X, Class) :- name(Class, C), has(X, rdf:type, T), subclass(T, C).

instance(action, X) :- distinct(X, has_type(X, dul:'Action')).
instance(event, X) :- distinct(X, has_type(X, dul:'Event')).
instance(physical_object, X) :- distinct(X, has_type(X, dul:'PhysicalObject')).

rule(actions_without_timeinterval).
rule(actions_without_tasks).
rule(actions_without_participants).
rule(participants_without_role).
rule(objects_without_location).

offender(actions_without_timeinterval, A) :-
    instance(action, A),
    \+ ( has(A, dul:hasTimeInterval, I), has(I, soma:hasIntervalBegin, _),
         has(I, soma:hasIntervalEnd, _) ).
offender(actions_without_tasks, A) :-
    instance(action, A),
    \+ ( has(A, dul:executesTask, T), has_type(T, dul:'Task') ).
offender(actions_without_participants, A) :-
    instance(action, A),
    \+ has(A, dul:hasParticipant, _).
offender(participants_without_role, P) :-
    instance(event, E), has(E, dul:hasParticipant, P),
    \+ has(_, dul:classifies, P).
offender(objects_without_location, O) :-
    instance(physical_object, O),
    \+ has(O, soma:hasLocalization, _).

report(Rule, Found) :-
    length(Found, N),
    format("~w ~d~n", [Rule, N]),
    forall(( member(X, Found), nth1(I, Found, X), I =< 10 ), format("  ~w~n", [X])).
