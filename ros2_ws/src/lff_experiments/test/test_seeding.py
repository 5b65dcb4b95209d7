"""Job seeds: the i-th child of the experiment's SeedSequence, whatever else happens."""
import numpy as np
import pytest

from lff_experiments.seeding import job_seed, seed_record


@pytest.mark.parametrize("experiment_seed", [0, 7, 2**40])
def test_job_seed_is_the_spawned_child_of_the_experiment_seed(experiment_seed):
    children = np.random.SeedSequence(experiment_seed).spawn(20)
    for index in (0, 1, 13, 19):
        ours = job_seed(experiment_seed, index)
        assert ours.spawn_key == children[index].spawn_key == (index,)
        assert np.array_equal(ours.generate_state(8), children[index].generate_state(8))


def test_job_seed_depends_on_seed_and_index_only():
    # the same in any order of asking, and different for other jobs or experiment seeds
    forward = [job_seed(3, i).generate_state(4).tolist() for i in range(10)]
    backward = [job_seed(3, i).generate_state(4).tolist() for i in reversed(range(10))][::-1]
    assert forward == backward
    assert len({tuple(s) for s in forward}) == 10
    assert job_seed(4, 0).generate_state(4).tolist() != forward[0]


def test_seed_record_is_json():
    assert seed_record(job_seed(5, 3)) == {"entropy": 5, "spawn_key": [3]}


@pytest.mark.parametrize("seed, index, bad", [(-1, 0, "experiment_seed"), (0, -2, "index"),
                                              (1.5, 0, "experiment_seed"), (0, True, "index")])
def test_bad_seed_or_index_is_named(seed, index, bad):
    with pytest.raises(ValueError, match=bad):
        job_seed(seed, index)


def test_a_shared_seed_depends_on_the_experiment_seed_and_key_not_on_the_job():
    from lff_experiments.seeding import shared_seed
    state = lambda seed: seed.generate_state(4).tolist()
    assert state(shared_seed(job_seed(3, 0), (1, 2))) == state(shared_seed(job_seed(3, 17), (1, 2)))
    assert state(shared_seed(job_seed(3, 0), (1, 2))) != state(shared_seed(job_seed(4, 0), (1, 2)))
    assert state(shared_seed(job_seed(3, 0), (1, 2))) != state(shared_seed(job_seed(3, 0), (2, 1)))
    # never a job's seed, nor a child a job spawns from its own
    jobs = [job_seed(3, i) for i in range(50)]
    taken = {tuple(state(s)) for j in jobs for s in (j, *j.spawn(3))}
    assert tuple(state(shared_seed(jobs[0], (0,)))) not in taken
    for bad in ((), (-1,), (1.0,)):
        with pytest.raises(ValueError, match="key"):
            shared_seed(jobs[0], bad)
