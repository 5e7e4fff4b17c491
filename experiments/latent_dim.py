"""Latent dimension 1, 2, 4 and 8 on the curved cliff: learning curves, three seeds each.

    python experiments/latent_dim.py [--minutes 15] [--small | --cpu]

On the GPU (and with ``--small``) the four dimensions are variants of one sweep program: 8-D
policies of which the first 1, 2, 4 or 8 command dimensions train (``--latent-active``), the rest
held at zero. That is the 1-, 2-, 4- or 8-D policy, and all twelve members cost about one
sweep's iterations. ``--cpu`` keeps the CPU study's four sweeps, one per dimension.
"""

from common import Experiment, parser

DIMS = ("1", "2", "4", "8")
TITLE = "curved cliff: latent dimension of the HL command"


def main() -> None:
    exp = Experiment("latent_dim", parser(__doc__, cpu_study=True).parse_args())
    if exp.profile == "cpu":
        exp.finish(exp.compare("cliff", {f"latent dimension {d}": ["--task", "cliff",
                                                                   "--latent-dim", d]
                                         for d in DIMS}, TITLE))
        return
    exp.finish(exp.compare_members(
        "cliff", ["--task", "cliff", "--latent-dim", DIMS[-1]],
        {f"latent dimension {d}": ["--latent-active", d] for d in DIMS}, TITLE))


if __name__ == "__main__":
    main()
