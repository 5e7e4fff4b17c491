from pixels2legs.bench.parts import main

main()
