"""``python -m pixels2legs.latent``: the command-line tool of ``pixels2legs.apps.latent``."""

if __name__ == "__main__":
    from pixels2legs.apps.latent import main

    main()
