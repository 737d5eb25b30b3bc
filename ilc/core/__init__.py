"""Shared helpers below every layer: argument validation, eigenvalue bookkeeping, strict
JSON, output paths checked before computing, memory budgets and progress bars."""
