"""The scene language as pydantic models: the AST. Frozen, no behaviour."""
