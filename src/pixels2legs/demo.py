"""``python -m pixels2legs.demo``: the command-line tool of ``pixels2legs.apps.demo``."""

if __name__ == "__main__":
    from pixels2legs.apps.demo import main

    main()
