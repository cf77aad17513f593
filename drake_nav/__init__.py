"""drake_nav: VESHP shortest-path planning and an Explicit Reference Governor for
differential-drive robots, built as a Drake systems diagram."""

from pathlib import Path as _Path

__version__ = "0.1.0"

#: The repository's ``models/`` folder: robot models and scenario files.
MODELS_DIR = _Path(__file__).resolve().parent.parent / "models"
