"""Test machinery shared by tests/python, tests/e2e and tests/benchmarks (importable as
``support``: pyproject's pytest ``pythonpath`` puts tests/ on the path)."""
