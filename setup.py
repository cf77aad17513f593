"""Packaging: the repository's top-level ``models/`` ships as ``drake_nav.models``
(pyproject.toml has the rest), so a non-editable install finds its scenarios."""

from setuptools import find_packages, setup

setup(
    packages=find_packages(include=["drake_nav*", "diagrams*"]) + ["drake_nav.models"],
    package_dir={"drake_nav.models": "models"},
)
