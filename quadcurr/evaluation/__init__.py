"""Evaluating controllers against the specification (docs/specification.md §3)."""
