"""The scripted people: fixed, distinct profiles within their documented ranges, whose
demonstrations are valid demonstrator parameters."""
import pytest

from lff_sim_bridge.task import get_task
from lff_teach.config import DEMONSTRATOR
from lff_teach.people import PEOPLE_PER_TASK, PROFILE_RANGES, people


def test_the_same_people_every_time_and_the_first_ones_whatever_the_count():
    assert people("flipup") == people("flipup")
    assert people("flipup", 3) == people("flipup")[:3]
    assert people("basket")[0] != people("flipup")[0]            # a stream per task
    assert [len(people(t)) for t in PEOPLE_PER_TASK] == [10, 3]


@pytest.mark.parametrize("task", list(PEOPLE_PER_TASK))
def test_profiles_lie_in_their_ranges_and_differ(task):
    drawn = people(task)
    for name, (low, high) in PROFILE_RANGES.items():
        values = [getattr(p, name) for p in drawn]
        assert all(low <= v <= high for v in values), name
        assert len(set(values)) == len(values), name
    assert [p.name for p in drawn] == [f"person{i:02d}" for i in range(1, len(drawn) + 1)]


def test_a_persons_demonstration_is_a_valid_demonstrator_configuration():
    task = get_task("flipup")
    person = people("flipup")[4]
    slow, fast = task.failure_modes
    for kind, aim in ((slow, person.slow_aim), (fast, person.fast_aim)):
        values = {**person.demonstrator_parameters(task, kind), "seed": person.seeds(1)[0]}
        config = DEMONSTRATOR.config(values)
        assert (config.kind, config.aim_scale, config.hesitation) == (kind, aim,
                                                                     person.hesitation)
    assert list(person.seeds(3)) == [5000, 5001, 5002]
    with pytest.raises(ValueError, match="failure mode of flipup"):
        person.demonstrator_parameters(task, "success")
