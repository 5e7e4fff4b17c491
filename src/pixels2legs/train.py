"""``python -m pixels2legs.train``: the command-line tool of ``pixels2legs.apps.train``."""

if __name__ == "__main__":
    from pixels2legs.apps.train import main

    main()
