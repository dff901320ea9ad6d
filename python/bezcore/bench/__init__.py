"""Benchmarks shipped with bezcore (``bezcore bench ...``); not part of the evaluation API."""
