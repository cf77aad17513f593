"""A Husky LCM bridge alone on memq://, stepped by hand, for tests."""

from pydrake.lcm import DrakeLcm
from pydrake.systems.analysis import Simulator

from drake_nav.hardware import COMMAND_CHANNEL, POSE_CHANNEL, HuskyLcmBridge
from drake_nav.hardware.lcmtypes import husky_command_t, husky_pose_t
from drake_nav.scenario import load_scenario

START = (1.0, 2.0, 0.5)
COVARIANCE = [1e-4, 0, 0, 0, 1e-4, 0, 0, 0, 4e-4]


class Bridge:
    """A bridge alone on memq://, stepped by hand; records every command it publishes."""

    def __init__(self, command=(0.4, -0.7)):
        self.robot = load_scenario("lab_two_cubes").robot_model
        self.lcm = DrakeLcm("memq://")
        self.bridge = HuskyLcmBridge(self.robot, self.lcm, initial_pose=START)
        self.context = self.bridge.CreateDefaultContext()
        self.set_command(command)
        self.published = []
        self.lcm.Subscribe(COMMAND_CHANNEL,
                           lambda data: self.published.append(husky_command_t.decode(data)))
        self.simulator = Simulator(self.bridge, self.context)
        self.simulator.Initialize()

    @property
    def time(self):
        return self.context.get_time()

    def set_command(self, command):
        self.bridge.GetInputPort("command").FixValue(self.context, command)

    def send_pose(self, t_measured=None, xytheta=(1.5, 2.5, 0.25), valid=True,
                  covariance=COVARIANCE, offset=0.0):
        message = husky_pose_t()
        t = self.time if t_measured is None else t_measured
        message.utime = round((t + offset) * 1e6)
        message.x, message.y, message.theta = xytheta
        message.covariance, message.valid = list(covariance), valid
        self.lcm.Publish(POSE_CHANNEL, message.encode())

    def advance(self, dt):
        self.simulator.AdvanceTo(self.time + dt)
        self.lcm.HandleSubscriptions(0)  # deliver the last commands published

    def output(self, name):
        return self.bridge.GetOutputPort(name).Eval(self.context)

    def counts(self):
        return self.bridge.message_counts(self.context)
