"""Writes the small synthetic maps of tests/data (run from the repository root):

* ``tiny_grid.yaml`` + ``tiny_grid.pgm``: a 6 × 4 m ROS map_server grid (0.1 m cells,
  trinary), an outer wall, an inner wall with a 1.2 m gap, a diagonal wall, a pillar,
  an unknown patch (205) and a closed empty box (a free hole nobody reaches);
* ``tiny_house.ifc``: an IFC 4 model made with ifcopenshell's API, two storeys
  ("Ground" at 0 m, "Upper" at 3 m); on Ground a 8 × 5 m room of four walls, a
  partition with a 1.0 m door opening (a door fills it), a 1.2 m opening in the outer
  wall, a column, a slab under it all and an IfcSpace per room.

``python tests/data/make_maps.py`` rewrites them (the tests use the committed files).
"""

from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent


def grid_pixels() -> np.ndarray:
    h, w = 40, 60  # rows (y), columns (x); 0.1 m cells
    image = np.full((h, w), 254, np.uint8)
    image[:2, :] = image[-2:, :] = 0
    image[:, :2] = image[:, -2:] = 0
    image[2:40, 30:32] = 0            # inner wall ...
    image[14:26, 30:32] = 254         # ... with a 1.2 m gap
    for k in range(12):               # a diagonal wall
        image[26 - k:28 - k, 8 + k:10 + k] = 0
    image[8:11, 45:48] = 0            # a pillar
    image[28:34, 40:50] = 205         # unknown
    image[30:37, 14:22] = 0           # a closed box ...
    image[32:35, 16:20] = 254         # ... with free space inside
    return image


def write_grid(folder: Path = HERE) -> Path:
    from PIL import Image

    Image.fromarray(grid_pixels()).save(folder / "tiny_grid.pgm")
    path = folder / "tiny_grid.yaml"
    path.write_text("image: tiny_grid.pgm\nmode: trinary\nresolution: 0.1\n"
                    "origin: [-1.0, 2.0, 0.0]\nnegate: 0\noccupied_thresh: 0.65\n"
                    "free_thresh: 0.25\n")
    return path


def write_house(path: Path = HERE / "tiny_house.ifc") -> Path:
    import ifcopenshell
    import ifcopenshell.api as api

    f = api.run("project.create_file", version="IFC4")
    project = api.run("root.create_entity", f, ifc_class="IfcProject", name="Tiny")
    metre = api.run("unit.add_si_unit", f, unit_type="LENGTHUNIT")
    api.run("unit.assign_unit", f, units=[metre, api.run("unit.add_si_unit", f,
                                                         unit_type="AREAUNIT")])
    model = api.run("context.add_context", f, context_type="Model")
    body = api.run("context.add_context", f, context_type="Model", context_identifier="Body",
                   target_view="MODEL_VIEW", parent=model)
    site = api.run("root.create_entity", f, ifc_class="IfcSite", name="Site")
    building = api.run("root.create_entity", f, ifc_class="IfcBuilding", name="House")
    api.run("aggregate.assign_object", f, relating_object=project, products=[site])
    api.run("aggregate.assign_object", f, relating_object=site, products=[building])
    storeys = []
    for name, z in (("Ground", 0.0), ("Upper", 3.0)):
        storey = api.run("root.create_entity", f, ifc_class="IfcBuildingStorey", name=name)
        storey.Elevation = z
        api.run("geometry.edit_object_placement", f, product=storey,
                matrix=_placement(0, 0, z))
        api.run("aggregate.assign_object", f, relating_object=building, products=[storey])
        storeys.append(storey)
    ground = storeys[0]

    def place(entity, x, y, z=0.0, angle=0.0):
        api.run("geometry.edit_object_placement", f, product=entity,
                matrix=_placement(x, y, z, angle))
        api.run("spatial.assign_container", f, relating_structure=ground, products=[entity])

    def wall(name, x, y, length, angle=0.0, thickness=0.2, height=2.8):
        w = api.run("root.create_entity", f, ifc_class="IfcWall", name=name)
        rep = api.run("geometry.add_wall_representation", f, context=body, length=length,
                      height=height, thickness=thickness)
        api.run("geometry.assign_representation", f, product=w, representation=rep)
        place(w, x, y, 0.0, angle)
        return w

    def opening(host, x, y, width, height, angle=0.0, depth=0.6, sill=0.0, fill=True):
        o = api.run("root.create_entity", f, ifc_class="IfcOpeningElement", name="opening")
        rep = api.run("geometry.add_wall_representation", f, context=body, length=width,
                      height=height, thickness=depth)
        api.run("geometry.assign_representation", f, product=o, representation=rep)
        api.run("geometry.edit_object_placement", f, product=o,
                matrix=_placement(x, y, sill, angle))
        api.run("feature.add_feature", f, feature=o, element=host)
        if fill:
            d = api.run("root.create_entity", f, ifc_class="IfcDoor", name="door")
            rep = api.run("geometry.add_wall_representation", f, context=body, length=width,
                          height=height, thickness=0.05)
            api.run("geometry.assign_representation", f, product=d, representation=rep)
            place(d, x, y + 0.075 if angle == 0 else y, 0.0, angle)
            api.run("feature.add_filling", f, opening=o, element=d)

    # Outer walls: a 8 x 5 m room (outer faces at x = 0, 8 and y = 0, 5).
    south = wall("south", 0.0, 0.0, 8.0)
    wall("north", 0.0, 4.8, 8.0)
    wall("west", 0.2, 0.2, 4.6, angle=90.0)
    wall("east", 8.0, 0.2, 4.6, angle=90.0)
    partition = wall("partition", 4.1, 0.2, 4.6, angle=90.0, thickness=0.2)
    # A 1.2 m opening in the south wall (no door: open), a 1.0 m door in the partition.
    opening(south, 1.5, -0.2, 1.2, 2.1, fill=False)
    opening(partition, 4.1, 2.0, 1.0, 2.1, angle=90.0, depth=0.6)
    # Move the partition's opening across its thickness (its local y is -x).
    column = api.run("root.create_entity", f, ifc_class="IfcColumn", name="column")
    profile = f.create_entity("IfcRectangleProfileDef", ProfileType="AREA", XDim=0.3,
                              YDim=0.3)
    rep = api.run("geometry.add_profile_representation", f, context=body, profile=profile,
                  depth=2.8)
    api.run("geometry.assign_representation", f, product=column, representation=rep)
    place(column, 6.0, 2.5)
    slab = api.run("root.create_entity", f, ifc_class="IfcSlab", name="floor")
    rep = api.run("geometry.add_slab_representation", f, context=body, depth=0.2)
    api.run("geometry.assign_representation", f, product=slab, representation=rep)
    place(slab, 0.0, 0.0, -0.2)
    for name, x0, x1 in (("west room", 0.2, 4.0), ("east room", 4.2, 7.8)):
        space = api.run("root.create_entity", f, ifc_class="IfcSpace", name=name)
        profile = f.create_entity("IfcRectangleProfileDef", ProfileType="AREA",
                                  XDim=x1 - x0, YDim=4.6)
        rep = api.run("geometry.add_profile_representation", f, context=body,
                      profile=profile, depth=2.8)
        api.run("geometry.assign_representation", f, product=space, representation=rep)
        api.run("geometry.edit_object_placement", f, product=space,
                matrix=_placement((x0 + x1) / 2, 2.5, 0.0))
        api.run("aggregate.assign_object", f, relating_object=ground, products=[space])
    f.write(str(path))
    assert ifcopenshell.open(str(path)).by_type("IfcWall")
    return path


def _placement(x, y, z, angle_degrees=0.0) -> np.ndarray:
    a = np.radians(angle_degrees)
    m = np.eye(4)
    m[:2, :2] = [[np.cos(a), -np.sin(a)], [np.sin(a), np.cos(a)]]
    m[:3, 3] = [x, y, z]
    return m


if __name__ == "__main__":
    print(write_grid(), write_house())
