"""The knowledge base: binds the rule engine to a dataset's event graphs and raw data."""
