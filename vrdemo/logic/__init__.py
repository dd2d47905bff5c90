"""The rule language: terms, parser, engine, built-ins, Allen relations. Knows nothing of RDF."""
