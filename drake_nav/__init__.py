"""drake_nav: VESHP shortest-path planning and an Explicit Reference Governor for
differential-drive robots, built as a Drake systems diagram."""

from pathlib import Path as _Path

__version__ = "0.1.0"



def _models_dir() -> _Path:
    """The repository's ``models/`` (a source checkout or an editable install), else
    the copy installed as the package data ``drake_nav/models`` (setup.py)."""
    here = _Path(__file__).resolve().parent
    checkout = here.parent / "models"
    return checkout if (checkout / "robots").is_dir() else here / "models"


#: Robot models and scenario files (``models/`` of the repository).
MODELS_DIR = _models_dir()


def find_resource(relative: str) -> _Path:
    """The path of a file shipped in ``models/`` (e.g. ``"robots/husky_a200.yaml"``),
    wherever drake_nav is installed; FileNotFoundError if there is none."""
    path = MODELS_DIR / relative
    if not path.exists():
        raise FileNotFoundError(f"no {relative!r} in {MODELS_DIR}")
    return path
