"""``python -m pixels2legs.evaluate``: the command-line tool of ``pixels2legs.apps.evaluate``."""

if __name__ == "__main__":
    from pixels2legs.apps.evaluate import main

    main()
