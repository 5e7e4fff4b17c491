"""``python -m pixels2legs.probe_hl``: the command-line tool of ``pixels2legs.apps.probe_hl``."""

if __name__ == "__main__":
    from pixels2legs.apps.probe_hl import main

    main()
