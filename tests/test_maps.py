"""Map importers (issue 15, docs/maps.md) on the small synthetic maps of tests/data and on
grids made here: the occupancy-grid polygons contain every blocked cell (the
conservativeness proof, checked), stay within a cell of them, honour negate, origin
and yaw; the IFC cut keeps openings open; a scenario's ``map:`` key and
``drake-nav import-map``."""

from __future__ import annotations

import math
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import shapely
import shapely.affinity

from drake_nav.cli import main
from drake_nav.errors import InputError
from drake_nav.maps import ifc
from drake_nav.maps.occupancy_grid import (GridMap, blocked_cells, conservative_polygons,
                                           exact_cell_union, load_occupancy_grid)
from drake_nav.planning import VeshpPlanner
from drake_nav.scenario import load_scenario

DATA = Path(__file__).parent / "data"
GRID = DATA / "tiny_grid.yaml"
HOUSE = DATA / "tiny_house.ifc"
sys.path.insert(0, str(DATA))
from make_maps import grid_pixels  # noqa: E402

#: How far (cells) the polygons may reach beyond the blocked cells: half a cell of
#: simplification, then growth by half a cell (its bevelled corners reach √2 times that).
SLACK = 0.5 + 0.5 * math.sqrt(2) + 1e-6


def cells_of(grid: GridMap) -> shapely.Geometry:
    return shapely.union_all(grid.cell_boxes())


def assert_conservative(polygons, cells, slack, filled=shapely.Polygon()):
    """Every blocked cell inside the polygons; no polygon point farther than ``slack``
    from a blocked cell, except in the ``filled`` holes."""
    union = shapely.union_all(polygons)
    assert shapely.difference(cells, union).area == 0.0
    near = shapely.union(cells.buffer(slack, join_style="mitre"), filled)
    assert shapely.difference(union, near).area < 1e-12


def write_grid(tmp_path, pixels, **fields):
    from PIL import Image

    Image.fromarray(pixels).save(tmp_path / "g.png")
    meta = {"image": "g.png", "resolution": 0.1, "origin": "[0.0, 0.0, 0.0]", "negate": 0,
            "occupied_thresh": 0.65, "free_thresh": 0.25, **fields}
    path = tmp_path / "g.yaml"
    path.write_text("".join(f"{k}: {v}\n" for k, v in meta.items()))
    return path


# -- occupancy grids -------------------------------------------------------------------


def test_tiny_grid_is_covered_within_a_cell():
    grid = load_occupancy_grid(GRID)
    cells = cells_of(grid)
    box_hole = shapely.box(0.6, 2.5, 1.0, 2.8)  # filled: too small for a robot
    assert_conservative(grid.polygons, cells, grid.resolution * SLACK, box_hole)
    assert all(not p.interiors for p in grid.polygons)
    assert grid.extent == pytest.approx((-1.0, 2.0, 5.0, 6.0))
    union = shapely.union_all(grid.polygons)
    # Free space stays free: the site inside its outer wall (a hole of the wall's ring),
    # the 1.2 m gap in the inner wall; the closed box's tiny hole (0.12 m²) is filled.
    for free in ([0.0, 4.0], [2.0, 4.0], [4.0, 4.0]):
        assert not union.intersects(shapely.Point(free)), free
    assert union.contains(shapely.Point(0.8, 2.65))
    # Unknown cells (205) are obstacles.
    assert union.contains(shapely.Point(3.5, 3.1))


@pytest.mark.parametrize("seed", range(12))
def test_random_grids_are_covered(seed):
    """The proof's claim, checked on noisy masks (the hard case for simplification:
    many small blobs, diagonal staircases, holes)."""
    rng = np.random.default_rng(seed)
    mask = rng.random((40, 50)) < rng.uniform(0.05, 0.5)
    if seed % 3 == 0:  # blobs instead of noise
        from scipy.ndimage import binary_dilation
        mask = binary_dilation(rng.random((40, 50)) < 0.02, iterations=int(rng.integers(1, 4)))
    polygons = conservative_polygons(mask)
    exact = exact_cell_union(mask)
    assert exact.area == mask.sum()
    assert_conservative(polygons, exact, SLACK)


def test_negate_and_colour_give_the_same_cells(tmp_path):
    pixels = grid_pixels()
    plain = load_occupancy_grid(write_grid(tmp_path, pixels)).blocked
    negated = load_occupancy_grid(write_grid(tmp_path, 255 - pixels, negate=1,
                                             mode="scale")).blocked
    # 205 (unknown in trinary) negated is 50: p = 0.196, free in scale mode.
    assert np.array_equal(plain & (pixels != 205), negated)
    rgb = np.repeat(pixels[:, :, None], 3, axis=2)
    assert np.array_equal(load_occupancy_grid(write_grid(tmp_path, rgb)).blocked, plain)


def test_modes():
    pixels = np.array([[0, 100, 160, 205, 230, 254, 255]], np.uint8)
    meta = {"free_thresh": 0.25, "occupied_thresh": 0.65}
    trinary = blocked_cells(pixels, None, {**meta, "mode": "trinary"})
    assert trinary.tolist() == [[True, True, True, True, False, False, False]]
    scale = blocked_cells(pixels, None, {**meta, "mode": "scale"})
    assert scale.tolist() == [[True, True, True, False, False, False, False]]
    raw = blocked_cells(np.array([[0, 20, 30, 100, 255]], np.uint8), None,
                        {**meta, "mode": "raw"})
    assert raw.tolist() == [[False, False, True, True, True]]
    alpha = np.array([[255, 0, 255, 255, 255, 255, 255]], np.uint8)
    assert blocked_cells(pixels, alpha, {**meta, "mode": "trinary"})[0, 1]


def test_origin_and_yaw_place_the_cells(tmp_path):
    """A single blocked cell at row 0 (top), column 2 of a 3 × 4 image, origin (1, 2)
    and yaw 90°: the cell's map-frame square [0.2, 0.3] × [0.2, 0.3] turns to
    [-0.3, -0.2] × [0.2, 0.3] about the origin."""
    pixels = np.full((3, 4), 254, np.uint8)
    pixels[0, 2] = 0
    path = write_grid(tmp_path, pixels, origin=f"[1.0, 2.0, {math.pi / 2}]")
    grid = load_occupancy_grid(path)
    (cell,) = grid.cell_boxes()
    assert cell.bounds == pytest.approx((0.7, 2.2, 0.8, 2.3))
    assert shapely.union_all(grid.polygons).contains(cell)
    assert grid.extent == pytest.approx((0.7, 2.0, 1.0, 2.4))


@pytest.mark.parametrize("yaw", [0.3, -2.0])
def test_rotated_grid_is_covered(tmp_path, yaw):
    grid = load_occupancy_grid(write_grid(tmp_path, grid_pixels(),
                                          origin=f"[5.0, -3.0, {yaw}]"))
    hole = shapely.affinity.affine_transform(shapely.box(16, 5, 20, 8), grid.grid_to_world)
    assert_conservative(grid.polygons, cells_of(grid), grid.resolution * SLACK, hole)


# -- IFC -------------------------------------------------------------------------------


def box_mesh(lo, hi):
    x0, y0, z0 = lo
    x1, y1, z1 = hi
    v = np.array([[x, y, z] for x in (x0, x1) for y in (y0, y1) for z in (z0, z1)], float)
    faces = [(0, 1, 3), (0, 3, 2), (4, 6, 7), (4, 7, 5), (0, 4, 5), (0, 5, 1),
             (2, 3, 7), (2, 7, 6), (0, 2, 6), (0, 6, 4), (1, 5, 7), (1, 7, 3)]
    return v, np.array(faces)


def test_section_of_a_box_and_of_a_tube():
    v, f = box_mesh((0, 0, 0), (2, 1, 3))
    section = ifc.section_of_mesh(v, f, 1.0)
    assert section.equals(shapely.box(0, 0, 2, 1))
    assert ifc.section_of_mesh(v, f, 3.5).is_empty
    # A plane through a face: vertices on it count as above (a solid is [z_min, z_max)).
    assert ifc.section_of_mesh(v, f, 0.0).is_empty
    assert ifc.section_of_mesh(v, f, 3.0).equals(shapely.box(0, 0, 2, 1))
    # A tube: the outer box and an inner box with its faces turned inward.
    vi, fi = box_mesh((0.5, 0.25, -1), (1.5, 0.75, 4))
    tube = ifc.section_of_mesh(np.r_[v, vi], np.r_[f, fi[:, ::-1] + len(v)], 1.0)
    assert tube.area == pytest.approx(2 - 0.5)
    assert not tube.contains(shapely.Point(1.0, 0.5))


def test_tiny_house_cut_keeps_openings_open():
    section = ifc.load_ifc(HOUSE, "Ground", 0.3)
    kinds = {kind for kind, _, _ in section.sections.values()}
    assert kinds == {"IfcWall", "IfcColumn"}  # no door, slab, space or opening
    union = shapely.union_all(section.polygons)
    assert not union.intersects(shapely.Point(2.1, 0.1))   # the south opening
    assert not union.intersects(shapely.Point(4.0, 2.5))   # the partition's door
    assert union.contains(shapely.Point(4.0, 1.0)) and union.contains(shapely.Point(6.0, 2.5))
    assert union.area == pytest.approx(
        2 * 8 * 0.2 + 2 * 4.6 * 0.2 + (4.6 - 1.0) * 0.2 - 1.2 * 0.2 + 0.09, rel=1e-6)
    assert section.extent == pytest.approx((-1.0, -1.0, 9.0, 6.0))
    # The room inside the four walls is a hole of their union: it stays free.
    assert all(not p.interiors for p in section.polygons)
    assert not union.intersects(shapely.Point(2.0, 2.5))


def test_storeys_by_name_and_index():
    model = ifc.open_model(HOUSE)
    assert [(s.index, s.name, s.elevation) for s in ifc.storeys(model)] == [
        (0, "Ground", 0.0), (1, "Upper", 3.0)]
    assert ifc.find_storey(model, 1, "x").name == "Upper"
    assert ifc.find_storey(model, "0", "x").name == "Ground"
    assert ifc.find_storey(model, None, "x").name == "Ground"
    with pytest.raises(InputError, match=r"no storey 'Roof' in the model \(storeys: 0 "
                                         r"'Ground' at 0.00 m, 1 'Upper' at 3.00 m\)"):
        ifc.find_storey(model, "Roof", "x")


def test_a_cut_above_everything_is_an_error():
    with pytest.raises(InputError, match="meets no wall or other element") as caught:
        ifc.load_ifc(HOUSE, "Upper", 0.3)
    assert caught.value.field == "cut_height"


# -- scenarios and the command line ----------------------------------------------------

SITE = """\
robot: {{model: jackal}}
map: {map}
start: [{start}, 0.0]
goals: [[{goal}]]
"""


def site(tmp_path, map_entry, start, goal, name="site.yaml"):
    for path in (GRID, DATA / "tiny_grid.pgm", HOUSE):
        shutil.copy(path, tmp_path / path.name)
    path = tmp_path / name
    path.write_text(SITE.format(map=map_entry, start=start, goal=goal))
    return path


def test_a_scenario_map_key_expands_to_modelled_polygons(tmp_path):
    path = site(tmp_path, "{occupancy_grid: tiny_grid.yaml}", "-0.3, 5.2", "4.3, 4.0")
    scenario = load_scenario(path)
    # The grid's extent [-1, 2]..[5, 6], grown so that the governor's tightened bounds
    # (δ_p = 0.1 × half the range in from them) still contain all of it.
    lo, hi = np.array(scenario.bounds.min), np.array(scenario.bounds.max)
    np.testing.assert_allclose(lo + 0.1 * (hi - lo) / 2, [-1.0, 2.0])
    np.testing.assert_allclose(hi - 0.1 * (hi - lo) / 2, [5.0, 6.0])
    assert scenario.obstacles and all(o.modelled and o.name.startswith("map[")
                                      for o in scenario.obstacles)
    path = VeshpPlanner.from_scenario(scenario).plan([-0.3, 5.2], [4.3, 4.0])
    assert path.length > math.dist([-0.3, 5.2], [4.3, 4.0])


def test_a_scenario_on_an_ifc_map_with_its_own_bounds(tmp_path):
    path = site(tmp_path, "{ifc: tiny_house.ifc, storey: Ground, cut_height: 0.5}",
                "2.0, 2.5", "6.0, 1.0")
    text = path.read_text() + "bounds: {min: [-0.5, -0.5], max: [8.5, 5.5]}\n"
    path.write_text(text)
    scenario = load_scenario(path)
    assert scenario.bounds.min == [-0.5, -0.5]
    planned = VeshpPlanner.from_scenario(scenario).plan([2.0, 2.5], [6.0, 1.0])
    assert planned.waypoints[:, 0].max() < 8.0  # through the 1 m door, not round the house


@pytest.mark.parametrize("source, extra", [(GRID, []), (HOUSE, ["--storey", "Ground"])])
def test_import_map_writes_a_scenario_that_loads(tmp_path, capsys, source, extra):
    output = tmp_path / "imported.yaml"
    assert main(["import-map", str(source), *extra, "--robot", "jackal", "-o",
                 str(output)]) == 0
    assert "wrote" in capsys.readouterr().out
    scenario = load_scenario(output)
    assert len(scenario.obstacles) >= 2
    start, goal = scenario.start[:2], scenario.goals[0]
    assert math.dist(start, goal) > 3.0  # placeholders far apart ...
    VeshpPlanner.from_scenario(scenario).plan(start, goal)  # ... and connected


def test_import_map_with_start_and_goal_and_plan_on_the_map_key(tmp_path, capsys):
    output = tmp_path / "imported.yaml"
    assert main(["import-map", str(GRID), "--robot", "jackal", "--start", "-0.3", "5.2",
                 "--goal", "4.3", "4", "-o", str(output)]) == 0
    scenario = load_scenario(output)
    assert scenario.start == [-0.3, 5.2, 0.0] and scenario.goals == [[4.3, 4.0]]
    capsys.readouterr()
    path = site(tmp_path, "{occupancy_grid: tiny_grid.yaml}", "-0.3, 5.2", "4.3, 4.0")
    assert main(["plan", str(path), "--start", "-0.3", "5.2", "--goal", "4.3", "4"]) == 0
    assert '"length_m"' in capsys.readouterr().out


def test_import_map_in_a_subprocess(tmp_path):
    output = tmp_path / "house.yaml"
    process = subprocess.run([sys.executable, "-m", "drake_nav.cli", "import-map", str(HOUSE),
                              "--cut-height", "1.0", "-o", str(output)],
                             capture_output=True, text=True, timeout=120)
    assert process.returncode == 0, process.stderr
    assert load_scenario(output).obstacles


def test_openings_subtracted_in_the_plane_agree_with_3d_booleans():
    """The importer subtracts openings' sections from their walls' (fast); cutting the
    meshes ifcopenshell made with its 3D booleans gives the same polygons."""
    model = ifc.open_model(HOUSE)
    planar = shapely.union_all([g for _, _, g in ifc.cut_elements(model, 0.3).values()])
    elements = [e for e in model.by_type("IfcElement")
                if not any(e.is_a(kind) for kind in ifc.EXCLUDED)]
    booleans = shapely.union_all([
        ifc.section_of_mesh(v, f, 0.3) for _, v, f in ifc.element_meshes(model, elements)])
    assert planar.symmetric_difference(booleans).area < 1e-9
