"""``python -m pixels2legs.render``: the command-line tool of ``pixels2legs.apps.render``.

MuJoCo binds its OpenGL backend when it is imported, so ``main`` chooses one first
(``pixels2legs.plots.gl``) and only then imports the renderer.
"""


def main(argv=None):
    from pixels2legs.plots import gl

    gl.choose_gl_backend()
    from pixels2legs.apps.render import main as render

    return render(argv)


if __name__ == "__main__":
    main()
