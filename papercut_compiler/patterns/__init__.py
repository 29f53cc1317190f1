"""Pattern synthesis (Section 4): the algorithms behind the pattern leaves, free of the schema."""
