"""The benchmarks: ``python -m pixels2legs.bench PART...`` (``pixels2legs.bench.parts``)."""
