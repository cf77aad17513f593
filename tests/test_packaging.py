"""A non-editable install (a wheel) finds its scenarios and robot models."""

import subprocess
import sys
import zipfile
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent


def test_a_wheel_ships_models_and_loads_a_scenario_outside_the_checkout(tmp_path):
    subprocess.run([sys.executable, "-m", "pip", "wheel", "-q", "--no-deps", "-w",
                    str(tmp_path / "dist"), str(REPO)], check=True, capture_output=True)
    (wheel,) = (tmp_path / "dist").glob("drake_nav-*.whl")
    names = zipfile.ZipFile(wheel).namelist()
    assert "drake_nav/models/construction_site.yaml" in names
    assert "drake_nav/models/robots/husky_a200.yaml" in names
    target = tmp_path / "site"
    subprocess.run([sys.executable, "-m", "pip", "install", "-q", "--no-deps", "--target",
                    str(target), str(wheel)], check=True, capture_output=True)
    code = ("import drake_nav; from drake_nav.scenario import load_scenario; "
            "s = load_scenario('construction_site'); print(drake_nav.MODELS_DIR, s.name)")
    # Run from elsewhere, with only the installed copy of drake_nav importable.
    out = subprocess.run([sys.executable, "-I", "-c",
                          f"import sys; sys.path.insert(0, {str(target)!r}); {code}"],
                         cwd=tmp_path, check=True, capture_output=True, text=True).stdout
    assert str(target) in out and "construction_site" in out
