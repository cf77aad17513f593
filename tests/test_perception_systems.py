"""LidarSensor and ObstacleMapper as Drake systems: ports, rates, seeding, Clone()."""

import math

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource

from drake_nav.geometry import ObstacleSet
from drake_nav.perception import LidarConfig, cast_rays
from drake_nav.scenario import Cylinder, Obstacle
from drake_nav.systems import LidarSensor, ObstacleMapper

CONFIG = LidarConfig(fov_deg=270.0, resolution_deg=1.0, range_max=10.0, rate_hz=20.0,
                     noise_m=0.01)
BOX = Obstacle(polygon=[[2, -1], [3, -1], [3, 1], [2, 1]])
POST = Obstacle(cylinder=Cylinder([0.0, 3.0], 0.3), modelled=False)
POSE = np.array([0.0, 0.0, 0.2])


def _scans(sensor, context, n):
    out = []
    for k in range(n):
        context.SetTime(k * sensor.period)
        context.SetDiscreteState(sensor.EvalUniquePeriodicDiscreteUpdate(context))
        out.append(sensor.GetOutputPort("scan").Eval(context).copy())
    return np.array(out)


def test_lidar_sensor_scans_the_true_world_with_seeded_noise():
    sensor = LidarSensor(CONFIG, [BOX, POST], seed=4)
    context = sensor.CreateDefaultContext()
    assert np.all(np.isinf(sensor.GetOutputPort("scan").Eval(context)))  # before the first
    assert sensor.GetOutputPort("scan_time").Eval(context)[0] == -math.inf
    sensor.get_input_port().FixValue(context, POSE)
    scans = _scans(sensor, context, 200)
    truth = cast_rays(POSE, sensor.angles(), [BOX, POST], CONFIG.range_max)
    np.testing.assert_array_equal(np.isinf(scans), np.broadcast_to(np.isinf(truth), scans.shape))
    error = scans[:, np.isfinite(truth)] - truth[np.isfinite(truth)]
    assert abs(error.mean()) < 1e-3 and error.std() == pytest.approx(0.01, rel=0.05)
    assert sensor.GetOutputPort("scan_time").Eval(context)[0] == pytest.approx(199 / 20)
    assert len(sensor.angles()) == sensor.get_output_port(0).size() == 271
    # Seeded: the same seed repeats, another differs; a Clone()d context continues alike.
    again = LidarSensor(CONFIG, ObstacleSet([BOX, POST]), seed=4)
    c2 = again.CreateDefaultContext()
    again.get_input_port().FixValue(c2, POSE)
    np.testing.assert_array_equal(_scans(again, c2, 200), scans)
    other = LidarSensor(CONFIG, [BOX, POST], seed=5)
    c3 = other.CreateDefaultContext()
    other.get_input_port().FixValue(c3, POSE)
    assert not np.array_equal(_scans(other, c3, 3), scans[:3])
    clone = context.Clone()
    np.testing.assert_array_equal(_scans(sensor, context, 3), _scans(sensor, clone, 3))


def test_lidar_sensor_rate_in_a_simulation_and_no_return_is_inf():
    sensor = LidarSensor(CONFIG, [], seed=0)
    context = sensor.CreateDefaultContext()
    sensor.get_input_port().FixValue(context, POSE)
    Simulator(sensor, context).AdvanceTo(1.0)
    assert context.get_discrete_state(2).GetAtIndex(0) == 20  # scans at 0, 0.05, ..., 0.95
    assert np.all(np.isinf(sensor.GetOutputPort("scan").Eval(context)))


def _mapper_context(mapper, scan, std=None):
    context = mapper.CreateDefaultContext()
    mapper.GetInputPort("scan").FixValue(context, scan)
    mapper.GetInputPort("pose").FixValue(context, POSE)
    if std is not None:
        mapper.GetInputPort("position_std").FixValue(context, [std])
    return context


def _step(mapper, context):
    """The mapper's update, as its periodic event would do it."""
    state = context.Clone().get_mutable_state()
    mapper.CalcForcedUnrestrictedUpdate(context, state)
    context.get_mutable_abstract_state(0).set_value(state.get_abstract_state(0).get_value())


def test_obstacle_mapper_detects_the_unmodelled_post_only():
    angles = CONFIG.angles()
    truth = cast_rays(POSE, angles, [BOX, POST], CONFIG.range_max)
    mapper = ObstacleMapper(CONFIG, [BOX], robot_radius=0.6)
    np.testing.assert_array_equal(mapper.angles(), angles)
    context = _mapper_context(mapper, truth)
    assert [o.name for o in mapper.GetOutputPort("obstacles").Eval(context).obstacles] == [""]
    assert mapper.GetOutputPort("detections").Eval(context) == []
    _step(mapper, context)
    detections = mapper.GetOutputPort("detections").Eval(context)
    # One detection, drawn as convex pieces (the post's front arc is split in two).
    assert [o.name for o in detections] == [f"detection_{k}" for k in range(len(detections))]
    assert len(mapper.obstacle_map(context).detections) == 1 and len(detections) == 2
    assert not any(o.modelled for o in detections)
    obstacles = mapper.GetOutputPort("obstacles").Eval(context)
    assert isinstance(obstacles, ObstacleSet) and len(obstacles) == 1 + len(detections)
    assert obstacles.signed_distance([0.0, 2.7])[0, 1:].min() < 0  # the post's near side
    first = mapper.obstacle_map(context)
    assert first.version == 1
    # The same scan again changes nothing: the same map, the same ObstacleSet.
    _step(mapper, context)
    assert mapper.obstacle_map(context) is first
    assert mapper.GetOutputPort("obstacles").Eval(context) is first.obstacle_set()


def test_obstacle_mapper_uses_the_position_std_and_clones_alike():
    angles = CONFIG.angles()
    truth = cast_rays(POSE, angles, [BOX, POST], CONFIG.range_max)
    mapper = ObstacleMapper(CONFIG, [BOX], robot_radius=0.6)
    margins = []
    for std in (None, 0.02):
        context = _mapper_context(mapper, truth, std)
        _step(mapper, context)
        margins.append(mapper.obstacle_map(context).detections[0].margin)
    assert margins[1] == pytest.approx(margins[0] + 3 * 0.02, abs=1e-9)
    context = _mapper_context(mapper, truth)
    mapper.GetInputPort("heading_std").FixValue(context, [0.005])
    _step(mapper, context)
    assert mapper.obstacle_map(context).detections[0].margin > margins[0] + 3 * 0.005 * 2.5
    context = _mapper_context(mapper, truth, 0.02)
    clone = context.Clone()
    for c in (context, clone):
        _step(mapper, c)
    a, b = (mapper.GetOutputPort("detections").Eval(c) for c in (context, clone))
    assert [o.polygon for o in a] == [o.polygon for o in b]


def test_lidar_and_mapper_in_a_diagram():
    builder = DiagramBuilder()
    pose = builder.AddSystem(ConstantVectorSource(POSE))
    lidar = builder.AddSystem(LidarSensor(CONFIG, [BOX, POST], seed=1))
    mapper = builder.AddSystem(ObstacleMapper(CONFIG, [BOX], robot_radius=0.6))
    builder.Connect(pose.get_output_port(), lidar.GetInputPort("pose"))
    builder.Connect(pose.get_output_port(), mapper.GetInputPort("pose"))
    builder.Connect(lidar.GetOutputPort("scan"), mapper.GetInputPort("scan"))
    builder.ExportOutput(mapper.GetOutputPort("detections"), "detections")
    diagram = builder.Build()
    simulator = Simulator(diagram)
    simulator.AdvanceTo(1.0)
    context = simulator.get_context()
    detections = diagram.GetOutputPort("detections").Eval(context)
    m = mapper.obstacle_map(mapper.GetMyContextFromRoot(context))
    assert len(m.detections) == 1 and len(detections) >= 1
    assert 1 <= m.version <= 20  # 20 scans, not every one news
