"""Latent dimension 1, 2, 4 and 8 on the curved cliff: learning curves, three seeds each.

    python experiments/latent_dim.py [--minutes 15] [--small | --cpu]
"""

from common import Experiment, parser


def main() -> None:
    exp = Experiment("latent_dim", parser(__doc__, cpu_study=True).parse_args())
    exp.finish(exp.compare("cliff", {f"latent dimension {d}": ["--task", "cliff",
                                                               "--latent-dim", d]
                                     for d in ("1", "2", "4", "8")},
                           "curved cliff: latent dimension of the HL command"))


if __name__ == "__main__":
    main()
