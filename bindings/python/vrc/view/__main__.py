"""python -m vrc.view [VOLUME] (also installed as vrc-view): a local web
editor of the volume's transfer function. See vrc.view.cli."""

from .cli import main

if __name__ == "__main__":
    raise SystemExit(main())
