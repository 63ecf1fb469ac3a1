"""Evaluating controllers against the specification (SPEC §3)."""
