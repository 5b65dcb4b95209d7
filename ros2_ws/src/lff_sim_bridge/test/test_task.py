"""The Task interface, proved with a tiny task: a free box on a table in front of the WAM.

The scene is written into the test's temporary directory and includes the installed-or-source
wam.xml by absolute path, exactly as a task scene in models/ includes it by file name.
"""
import math

import numpy as np
import pytest

from lff_sim_bridge import task as task_module
from lff_sim_bridge.assets import model_path
from lff_sim_bridge.sim import Simulation
from lff_sim_bridge.task import Outcome, Task, get_task, register_task, task_names

TABLE_TOP = 0.4  # [m]
BOX_HALF = 0.03  # [m]
SCENE = """<mujoco model="wam_box">
  <include file="{robot}"/>
  <worldbody>
    <body name="table" pos="0.75 0 0.2">
      <geom name="table" type="box" size="0.25 0.4 0.2" rgba="0.6 0.45 0.3 1"/>
    </body>
    <body name="box" pos="0.85 0 0.43">
      <freejoint name="box"/>
      <geom name="box" type="box" size="{half} {half} {half}" mass="0.2" rgba="0.9 0.6 0.1 1"/>
    </body>
  </worldbody>
</mujoco>
"""


class BoxTask(Task):
    """Succeeds when the box has fallen off the table; the box's x is drawn at each reset."""

    name = "test_box"
    robot = "wam"
    controlled_joints = ("wam/base_yaw_joint", "wam/elbow_pitch_joint")
    initial_position = {"wam/wrist_pitch_joint": 0.2}
    timeout = 0.5

    def __init__(self, scene="", box_x=(0.8, 0.9)):
        self.scene = scene
        self.box_x = box_x
        self.updates = 0

    def reset(self, model, data, rng):
        qpos = model.jnt_qposadr[model.joint("box").id]
        data.qpos[qpos:qpos + 7] = [rng.uniform(*self.box_x), 0.0, TABLE_TOP + BOX_HALF,
                                    1.0, 0.0, 0.0, 0.0]

    def update(self, model, data):
        self.updates += 1
        if data.body("box").xpos[2] < TABLE_TOP - 0.1:
            return Outcome(success=True, time=data.time, reward=1.0, note="box off the table")
        return None


@pytest.fixture
def scene(tmp_path):
    path = tmp_path / "wam_box.xml"
    path.write_text(SCENE.format(robot=model_path("wam.xml"), half=BOX_HALF))
    return str(path)


def _box_x(sim):
    return float(sim.data.body("box").xpos[0])


def test_scene_adds_objects_to_the_robot_model(scene):
    sim = Simulation("wam", BoxTask(scene))
    assert sim.joint_names == sim.robot.joint_names  # the box's free joint is not reported
    assert sim.controlled_joints == BoxTask.controlled_joints
    assert sim.model.nq == 7 + 7
    # The box is not gravity compensated (only the robot's links are): it rests on the table,
    # the only contact in the scene.
    for _ in range(250):
        sim.step()
    assert sim.data.body("box").xpos[2] == pytest.approx(TABLE_TOP + BOX_HALF, abs=1e-3)
    touching = {frozenset((sim.model.geom(c.geom1).name, sim.model.geom(c.geom2).name))
                for c in sim.data.contact}
    assert touching == {frozenset(("table", "box"))}


def test_task_initial_position_and_home_pose_start_the_trial(scene):
    sim = Simulation("wam", BoxTask(scene))
    expected = sim.robot.home.copy()
    expected[sim.robot.index("wam/wrist_pitch_joint")] = 0.2
    np.testing.assert_array_equal(sim.joint_state().position, expected)


def test_reset_randomness_is_reproducible_from_the_seed(scene):
    sim = Simulation("wam", BoxTask(scene), seed=11)
    first = _box_x(sim)
    second = (sim.reset(), _box_x(sim))[1]
    assert first != second  # seed=None continues the stream: a new trial
    assert 0.8 <= first <= 0.9 and 0.8 <= second <= 0.9
    sim.reset(seed=11)
    assert _box_x(sim) == first
    other = Simulation("wam", BoxTask(scene), seed=11)
    assert _box_x(other) == first
    assert (other.reset(), _box_x(other))[1] == second
    expected = np.random.default_rng(11).uniform(0.8, 0.9)
    assert first == expected  # the task draws from the Simulation's generator, nothing else


def test_timeout_ends_a_trial_without_verdict(scene):
    sim = Simulation("wam", BoxTask(scene))
    for _ in range(249):
        sim.step()
        assert sim.outcome() is None
    sim.step()
    outcome = sim.outcome()
    assert outcome.success is False and outcome.failure_mode == "timeout"
    assert outcome.time == pytest.approx(0.5) and math.isnan(outcome.reward)
    sim.step()
    assert sim.outcome() is outcome
    sim.reset()
    assert sim.outcome() is None


def test_task_verdict_is_latched_and_update_stops(scene):
    task = BoxTask(scene, box_x=(1.1, 1.1))  # beyond the table's edge: it falls
    sim = Simulation("wam", task)
    while sim.outcome() is None:
        sim.step()
    outcome = sim.outcome()
    assert outcome.success and outcome.reward == 1.0 and outcome.note == "box off the table"
    # Free fall of the box's centre from 0.43 m to 0.3 m: t = sqrt(2 h / g).
    assert outcome.time == pytest.approx(math.sqrt(2 * 0.13 / 9.81), abs=0.004)
    calls = task.updates
    sim.step()
    assert task.updates == calls and sim.outcome() is outcome


def test_simulation_checks_the_task(scene):
    with pytest.raises(ValueError, match="'test_box' is a task for 'wam', not 'ur5'"):
        Simulation("ur5", BoxTask(scene))
    with pytest.raises(ValueError, match="file_name: no MJCF file"):
        Simulation("wam", BoxTask(scene + ".missing"))
    bad = BoxTask(scene)
    bad.initial_position = {"wam/wrist_pitch_joint": 2.0}
    with pytest.raises(ValueError, match="task.initial_position: wam/wrist_pitch_joint = 2.0"):
        Simulation("wam", bad)
    bad = BoxTask(scene)
    bad.timeout = 0.0
    with pytest.raises(ValueError, match="task.timeout: expected a positive time"):
        Simulation("wam", bad)
    with pytest.raises(ValueError, match="task: expected a Task"):
        Simulation("wam", object())


def test_scene_must_include_the_robot(tmp_path):
    path = tmp_path / "empty.xml"
    path.write_text('<mujoco><option integrator="implicitfast"/></mujoco>')
    task = BoxTask(str(path))
    with pytest.raises(ValueError, match="does not include the wam model"):
        Simulation("wam", task)


@pytest.fixture
def registry(monkeypatch):
    """The registry, restored after the test."""
    monkeypatch.setattr(task_module, "_REGISTRY", dict(task_module._REGISTRY))
    return task_module._REGISTRY


def test_registry_registers_and_makes_tasks(registry):
    assert register_task(BoxTask) is BoxTask
    assert register_task(BoxTask) is BoxTask  # registering the same class again is harmless
    assert "test_box" in task_names()
    made = get_task("test_box")
    assert isinstance(made, BoxTask) and made is not get_task("test_box")

    class Impostor(BoxTask):
        pass

    with pytest.raises(ValueError, match="task 'test_box' is already registered by BoxTask"):
        register_task(Impostor)
    with pytest.raises(ValueError, match="task: unknown task 'nope'"):
        get_task("nope")
    with pytest.raises(ValueError, match="expected a Task subclass"):
        register_task(int)

    class Nameless(Task):
        robot, scene, controlled_joints, timeout = "wam", "x.xml", (), 1.0

        def reset(self, model, data, rng):
            pass

        def update(self, model, data):
            return None

    with pytest.raises(ValueError, match="Nameless needs a class attribute name"):
        register_task(Nameless)


def test_task_by_name_in_the_simulation(registry, scene):
    @register_task
    class NamedBox(BoxTask):
        name = "test_named_box"

        def __init__(self):
            super().__init__(scene)

    sim = Simulation("wam", "test_named_box")
    assert isinstance(sim.task, NamedBox) and sim.model.nq == 14


@pytest.mark.parametrize("kwargs, message", [
    (dict(success=True, failure_mode="too_much", time=1.0), "failure_mode must be empty on success"),
    (dict(success=False, reward=1.5, time=1.0), r"reward must be in \[0, 1\] or NaN"),
    (dict(success=False, time=math.nan), "time must be finite"),
    (dict(success="yes", time=1.0), "success must be a bool"),
])
def test_outcome_is_validated(kwargs, message):
    with pytest.raises(ValueError, match=message):
        Outcome(**kwargs)


def test_absolute_scene_paths_must_exist(tmp_path):
    with pytest.raises(ValueError, match="no MJCF file at"):
        model_path(tmp_path / "none.xml")
