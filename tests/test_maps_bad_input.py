"""Bad maps (issue 15, item 3): one table, as in tests/test_bad_input.py. Each row is a
bad map given to one entry point — a scenario's ``map:`` key (``load_scenario``), or the
command line (``drake-nav import-map | simulate | plan``, in-process or in a
subprocess); each must give an InputError whose message names the file, the field and
the reason, and the CLI must exit 2 with one line on stderr and no traceback."""

from __future__ import annotations

import dataclasses as dc
import shutil
from pathlib import Path

import pytest
from test_bad_input import _run_cli

from drake_nav.errors import InputError
from drake_nav.scenario import load_scenario

DATA = Path(__file__).parent / "data"
GRID_YAML = (DATA / "tiny_grid.yaml").read_text()
#: drake-nav import-map of the case's grid file g.yaml.
IMPORT_GRID = ("import-map", "{tmp}/g.yaml", "-o", "{tmp}/o.yaml")
SITE = "robot: {{model: jackal}}\nmap: {map}\nstart: [-0.3, 5.2, 0.0]\ngoals: [[4.3, 4.0]]\n"


@dc.dataclass
class Case:
    kind: str
    entry: str  # "load_scenario", "cli" or "cli subprocess"
    files: dict  # name -> text (or bytes); "{tmp}" in the arguments is tmp_path
    args: tuple  # the CLI's arguments, or (scenario file name,)
    where: str
    reason: str


def grid(**changes) -> str:
    """tiny_grid.yaml with fields changed (None removes one)."""
    lines = dict(line.split(": ", 1) for line in GRID_YAML.splitlines())
    for key, value in changes.items():
        if value is None:
            lines.pop(key)
        else:
            lines[key] = str(value)
    return "".join(f"{k}: {v}\n" for k, v in lines.items())


def site(map_entry: str) -> str:
    return SITE.format(map=map_entry)


ON_GRID = site("{occupancy_grid: g.yaml}")
ON_HOUSE = "robot: {{model: jackal}}\nmap: {map}\nstart: [2.0, 2.5, 0.0]\ngoals: [[6.0, 1.0]]\n"

CASES = [
    # --- occupancy grids
    Case("missing image", "load_scenario", {"g.yaml": grid(image="none.pgm"), "s.yaml": ON_GRID},
         ("s.yaml",), "{tmp}/s.yaml: map.occupancy_grid: {tmp}/g.yaml: image",
         "the image {tmp}/none.pgm is not found"),
    Case("threshold above 1", "load_scenario", {"g.yaml": grid(occupied_thresh=1.5),
                                                "s.yaml": ON_GRID},
         ("s.yaml",), "g.yaml: occupied_thresh", "must be in [0, 1], got 1.5"),
    Case("negative threshold", "cli", {"g.yaml": grid(free_thresh=-0.1)},
         IMPORT_GRID, "g.yaml: free_thresh",
         "must be in [0, 1], got -0.1"),
    Case("free threshold not below occupied", "cli subprocess",
         {"g.yaml": grid(free_thresh=0.7)}, IMPORT_GRID,
         "g.yaml: free_thresh", "free_thresh 0.7 must be below occupied_thresh 0.65"),
    Case("missing field", "cli", {"g.yaml": grid(resolution=None)},
         IMPORT_GRID, "g.yaml: resolution",
         "required field is missing"),
    Case("zero resolution", "cli", {"g.yaml": grid(resolution=0)},
         IMPORT_GRID, "g.yaml: resolution",
         "must be positive"),
    Case("unknown mode", "cli", {"g.yaml": grid(mode="fuzzy")},
         IMPORT_GRID, "g.yaml: mode",
         "unknown mode 'fuzzy'"),
    Case("bad negate", "cli", {"g.yaml": grid(negate=2)},
         IMPORT_GRID, "g.yaml: negate",
         "expected 0 or 1"),
    Case("origin without yaw", "cli", {"g.yaml": grid(origin="[1.0, 2.0]")},
         IMPORT_GRID, "g.yaml: origin",
         "expected [x, y, yaw]"),
    Case("unknown grid field", "cli", {"g.yaml": grid(colour="red")},
         IMPORT_GRID, "g.yaml: colour",
         "unknown field"),
    Case("unreadable image", "cli", {"g.yaml": grid(), "tiny_grid.pgm": b"P5 nonsense"},
         IMPORT_GRID, "g.yaml: image",
         "cannot be read"),
    Case("not YAML", "cli", {"g.yaml": "image: [unclosed"},
         IMPORT_GRID, "g.yaml", "not valid YAML"),
    Case("missing map file", "cli subprocess", {"s.yaml": site("{occupancy_grid: none.yaml}")},
         ("simulate", "{tmp}/s.yaml"), "{tmp}/s.yaml: map.occupancy_grid: {tmp}/none.yaml",
         "file not found"),
    Case("storey on a grid", "load_scenario",
         {"g.yaml": grid(), "s.yaml": site("{occupancy_grid: g.yaml, storey: Ground}")},
         ("s.yaml",), "s.yaml: map.storey", "only for an IFC model"),
    Case("both kinds of map", "load_scenario",
         {"g.yaml": grid(), "s.yaml": site("{occupancy_grid: g.yaml, ifc: h.ifc}")},
         ("s.yaml",), "s.yaml: map", "needs exactly one of 'occupancy_grid' or 'ifc'"),
    Case("empty map entry", "load_scenario", {"s.yaml": site("{}")}, ("s.yaml",), "s.yaml: map",
         "needs exactly one"),
    Case("unknown map key", "load_scenario", {"s.yaml": site("{grid: g.yaml}")}, ("s.yaml",),
         "s.yaml: map.grid", "unknown field 'grid'"),
    Case("no bounds and no map", "load_scenario",
         {"s.yaml": "robot: {model: jackal}\nstart: [0.0, 0.0, 0.0]\ngoals: [[1.0, 1.0]]\n"},
         ("s.yaml",), "s.yaml: bounds", "required field is missing"),
    Case("start inside a map obstacle", "load_scenario",
         {"g.yaml": grid(), "s.yaml": ON_GRID.replace("[-0.3, 5.2, 0.0]", "[-0.9, 4.0, 0.0]")},
         ("s.yaml",), "s.yaml: start", "inside obstacle map["),
    Case("goal in a filled hole", "cli",
         {"g.yaml": grid(), "s.yaml": ON_GRID}, ("plan", "{tmp}/s.yaml", "--start", "-0.3",
                                                "5.2", "--goal", "0.8", "2.65"),
         "goal: [0.8, 2.65]", "is inside obstacle map["),
    Case("grid file of the wrong kind", "load_scenario",
         {"s.yaml": site("{occupancy_grid: tiny_house.ifc}")}, ("s.yaml",),
         "s.yaml: map.occupancy_grid", "is not a .yaml file"),
    Case("unknown kind of map", "cli", {"m.png": b"\x89PNG"},
         ("import-map", "{tmp}/m.png", "-o", "{tmp}/o.yaml"), "m.png",
         "unknown kind of map '.png'"),
    # --- IFC
    Case("missing storey", "load_scenario",
         {"s.yaml": ON_HOUSE.format(map="{ifc: tiny_house.ifc, storey: Keller}")}, ("s.yaml",),
         "s.yaml: map.ifc: {tmp}/tiny_house.ifc: storey",
         "no storey 'Keller' in the model (storeys: 0 'Ground' at 0.00 m, 1 'Upper' at 3.00 m)"),
    Case("storey index out of range", "cli", {},
         ("import-map", "{tmp}/tiny_house.ifc", "--storey", "7", "-o", "{tmp}/o.yaml"),
         "tiny_house.ifc: storey", "no storey '7'"),
    Case("empty cut", "cli subprocess", {},
         ("import-map", "{tmp}/tiny_house.ifc", "--storey", "Upper", "-o", "{tmp}/o.yaml"),
         "tiny_house.ifc: cut_height", "meets no wall or other element"),
    Case("cut above the walls", "load_scenario",
         {"s.yaml": ON_HOUSE.format(map="{ifc: tiny_house.ifc, cut_height: 5.0}")}, ("s.yaml",),
         "map.ifc: {tmp}/tiny_house.ifc: cut_height", "meets no wall"),
    Case("negative cut height", "cli", {},
         ("import-map", "{tmp}/tiny_house.ifc", "--cut-height", "-1", "-o", "{tmp}/o.yaml"),
         "tiny_house.ifc: cut_height", "must be a positive height"),
    Case("unreadable IFC", "cli", {"bad.ifc": "ISO-10303-21;\nnot really\n"},
         ("import-map", "{tmp}/bad.ifc", "-o", "{tmp}/o.yaml"), "bad.ifc",
         "not a readable IFC file"),
    Case("binary junk as IFC", "load_scenario",
         {"bad.ifc": bytes(range(256)), "s.yaml": ON_HOUSE.format(map="{ifc: bad.ifc}")},
         ("s.yaml",), "map.ifc: {tmp}/bad.ifc", "not a readable IFC file"),
    Case("missing IFC", "cli", {},
         ("import-map", "{tmp}/none.ifc", "-o", "{tmp}/o.yaml"), "none.ifc", "file not found"),
    Case("half a mission", "cli", {},
         ("import-map", "{tmp}/tiny_house.ifc", "--start", "1", "1", "-o", "{tmp}/o.yaml"),
         "command line", "give both --start and --goal"),
]


def _prepare(case: Case, tmp: Path) -> list[str]:
    for path in (DATA / "tiny_grid.pgm", DATA / "tiny_house.ifc"):
        shutil.copy(path, tmp / path.name)
    for name, content in case.files.items():
        (tmp / name).write_bytes(content if isinstance(content, bytes) else content.encode())
    return [a.replace("{tmp}", str(tmp)) for a in case.args]


@pytest.mark.parametrize("case", CASES, ids=[f"{c.entry}: {c.kind}" for c in CASES])
def test_bad_maps_give_a_typed_error_naming_where_and_why(case, tmp_path, capsys):
    args = _prepare(case, tmp_path)
    if case.entry == "load_scenario":
        with pytest.raises(InputError) as caught:
            load_scenario(tmp_path / args[0])
        message = str(caught.value)
    else:
        message = _run_cli(case.entry, args, capsys)
    assert case.where.replace("{tmp}", str(tmp_path)) in message, message
    assert case.reason.replace("{tmp}", str(tmp_path)) in message, message


def test_the_issue_s_kinds_are_in_the_table():
    kinds = {c.kind for c in CASES}
    assert {"missing image", "threshold above 1", "negative threshold",
            "free threshold not below occupied", "missing storey", "empty cut",
            "unreadable IFC", "unreadable image"} <= kinds
