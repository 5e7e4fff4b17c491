"""``python -m pixels2legs.show``: the command-line tool of ``pixels2legs.apps.show``."""

if __name__ == "__main__":
    from pixels2legs.apps.show import main

    main()
