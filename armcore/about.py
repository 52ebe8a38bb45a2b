"""Who made the arm's models, their version and license, and the paper's experiment (0 to 10 s)."""

ABOUT = dict(author="fmi-arm-cosim", version="1.0.0", license="MIT", default_experiment=(0.0, 10.0, 1e-4))
