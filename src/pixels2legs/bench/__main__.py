"""``python -m pixels2legs.bench PART``: the benchmarks of ``pixels2legs.bench.parts``."""

from pixels2legs.bench.parts import main

main()
