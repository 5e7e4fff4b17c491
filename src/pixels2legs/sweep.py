"""``python -m pixels2legs.sweep``: the command-line tool of ``pixels2legs.apps.sweep``."""

if __name__ == "__main__":
    from pixels2legs.apps.sweep import main

    main()
