"""Unit tests of :func:`bondlift.numerics.partition.choose_partition`.

The selection of dependent momenta is checked on small hand-made constraint
Jacobians whose well- and ill-conditioned column sets are known by construction.

Notes
-----
References and tolerances, test by test:

- well-conditioned block: the hand-made matrix has one nearly parallel column pair
  (condition ~2e6 if both were taken); the chosen block must be square and have a
  condition number below 10.
- ``prefer``: the expected dependent set is fixed by construction (the only full-rank
  set among the non-preferred candidates); exact equality of indices.
- fallback: the non-preferred candidates are rank 1 (parallel or too few columns); the
  chosen set must contain a preferred index and be full rank (condition below 10).
- rank deficiency / too few candidates / no constraints: ``None`` exactly, including a
  redundancy perturbed at 1e-13 relative (below ``RANK_TOLERANCE`` = 1e-9).
- complement: exact set and order equality with ``range(state_count)``.
- condition number: equal to ``numpy.linalg.cond`` of the chosen columns to rel 1e-12
  (both are the same SVD ratio; only the column order may differ).
- units: scaling candidate columns by powers of two (exact in floating point) leaves
  the choice unchanged.
"""

import numpy as np
import pytest

from bondlift.numerics.partition import RANK_TOLERANCE, Partition, choose_partition


def test_picks_a_square_well_conditioned_block():
    # columns 0 and 1 are nearly parallel: taking the first two candidates would give
    # cond ~ 2e6; column 4 is not a candidate (a position state) and must never be taken
    jacobian = np.array([[1.0, 1.0, 0.0, 0.0, 7.0],
                         [0.0, 1e-6, 1.0, 0.0, 7.0]])
    naive = np.linalg.cond(jacobian[:, [0, 1]])
    partition = choose_partition(jacobian, [0, 1, 2, 3], 5)
    assert isinstance(partition, Partition)
    assert len(partition.dependent) == jacobian.shape[0]  # square C_D
    assert 2 in partition.dependent and 4 not in partition.dependent
    assert set(partition.dependent) != {0, 1}
    assert naive > 1e6
    assert partition.condition < 10.0


def test_single_constraint_takes_a_column_it_involves():
    # one constraint, candidates with a zero column: the zero column cannot be dependent
    jacobian = np.array([[0.0, 0.0, 3.0]])
    partition = choose_partition(jacobian, [0, 1, 2], 3)
    assert partition.dependent == (2,)
    assert partition.independent == (0, 1)
    assert partition.condition == pytest.approx(1.0)


def test_prefer_is_honoured_when_the_others_have_full_rank():
    # columns 0, 1 would make a perfect block, but they are preferred: 2, 3 are
    # full rank, so they become dependent
    jacobian = np.array([[1.0, 0.0, 1.0, 1.0],
                         [0.0, 1.0, 1.0, -1.0]])
    partition = choose_partition(jacobian, [0, 1, 2, 3], 4, prefer=[0, 1])
    assert partition.dependent == (2, 3)
    assert partition.independent == (0, 1)


def test_prefer_is_honoured_even_over_a_better_conditioned_block():
    # the remaining candidates are full rank but worse conditioned (cond ~ 2e3 against
    # ~1 with column 0): "keep independent if the others suffice" means full rank
    jacobian = np.array([[1.0, 1.0, 1.0],
                         [1.0, 0.0, 1e-3]])
    partition = choose_partition(jacobian, [0, 1, 2], 3, prefer=[0])
    assert partition.dependent == (1, 2)
    assert 0 in partition.independent
    assert partition.condition == pytest.approx(np.linalg.cond(jacobian[:, [1, 2]]), rel=1e-12)
    assert partition.condition > 1e3


def test_prefer_falls_back_to_all_candidates_when_the_others_are_rank_deficient():
    # without column 0 the candidates 1 and 2 are parallel (rank 1 < 2 constraints)
    jacobian = np.array([[1.0, 0.0, 0.0],
                         [0.0, 1.0, 2.0]])
    partition = choose_partition(jacobian, [0, 1, 2], 3, prefer=[0])
    assert partition is not None
    assert 0 in partition.dependent
    assert len(partition.dependent) == 2
    assert partition.condition < 10.0


def test_prefer_falls_back_when_too_few_others_remain():
    # two constraints, three candidates, two preferred: one other column cannot do
    jacobian = np.array([[1.0, 0.0, 1.0],
                         [0.0, 1.0, 1.0]])
    partition = choose_partition(jacobian, [0, 1, 2], 3, prefer=[0, 1])
    assert partition is not None
    assert len(partition.dependent) == 2
    assert set(partition.dependent) & {0, 1}
    assert partition.condition < 10.0


def test_prefer_outside_the_candidates_is_ignored():
    jacobian = np.array([[1.0, 0.0, 5.0],
                         [0.0, 1.0, 5.0]])
    plain = choose_partition(jacobian, [0, 1], 3)
    preferring_a_position = choose_partition(jacobian, [0, 1], 3, prefer=[2])
    assert plain == preferring_a_position
    assert plain.dependent == (0, 1)


@pytest.mark.parametrize("jacobian", [
    np.array([[1.0, 2.0, 3.0],
              [2.0, 4.0, 6.0]]),                      # second row = 2 x first
    np.array([[1.0, 2.0, 3.0],
              [1.0, 2.0, 3.0 * (1 + 1e-13)]]),        # redundant up to round-off
    np.array([[1.0, 0.0, 0.0],
              [0.0, 0.0, 0.0]]),                      # a constraint on no candidate
    np.array([[1.0, 0.0, 1.0],
              [0.0, 1.0, 1.0],
              [1.0, 1.0, 2.0]]),                      # third = first + second
])
def test_redundant_constraints_give_none(jacobian):
    assert RANK_TOLERANCE > 1e-13
    assert choose_partition(jacobian, list(range(jacobian.shape[1])), jacobian.shape[1]) is None
    # prefer cannot rescue a rank-deficient system either
    assert choose_partition(jacobian, list(range(jacobian.shape[1])), jacobian.shape[1],
                            prefer=[0]) is None


def test_full_rank_only_through_non_candidates_gives_none():
    # the constraints are independent, but the candidates (0, 2) span only one direction
    jacobian = np.array([[1.0, 0.0, 0.0],
                         [0.0, 1.0, 0.0]])
    assert choose_partition(jacobian, [0, 2], 3) is None


def test_fewer_candidates_than_constraints_gives_none():
    assert choose_partition(np.eye(3), [0, 1], 3) is None
    assert choose_partition(np.eye(3, 5), [0, 1, 4], 5) is None  # column 4 is zero


def test_no_constraints_gives_none():
    assert choose_partition(np.zeros((0, 4)), [0, 1, 2], 4) is None


def test_independent_is_the_complement_in_order():
    rng = np.random.default_rng(7)
    state_count = 9
    candidates = [1, 2, 4, 6, 8]
    jacobian = np.zeros((3, state_count))
    jacobian[:, candidates] = rng.normal(size=(3, len(candidates)))
    jacobian[:, [0, 3]] = rng.normal(size=(3, 2))  # non-candidate columns, ignored
    partition = choose_partition(jacobian, candidates, state_count)
    assert len(partition.dependent) == 3
    assert set(partition.dependent) <= set(candidates)
    assert list(partition.dependent) == sorted(partition.dependent)
    assert partition.independent == tuple(i for i in range(state_count)
                                          if i not in partition.dependent)


@pytest.mark.parametrize("constraints, states, seed", [(1, 3, 0), (2, 4, 1), (3, 7, 2),
                                                       (5, 8, 3), (4, 4, 4)])
def test_condition_is_that_of_the_chosen_block(constraints, states, seed):
    rng = np.random.default_rng(seed)
    jacobian = rng.normal(size=(constraints, states)) * rng.uniform(0.1, 10, size=states)
    partition = choose_partition(jacobian, list(range(states)), states)
    assert partition is not None
    block = jacobian[:, list(partition.dependent)]
    assert block.shape == (constraints, constraints)
    assert partition.condition == pytest.approx(np.linalg.cond(block), rel=1e-12)


def test_choice_does_not_depend_on_the_units_of_the_momenta():
    # a momentum in other units scales its column: powers of two keep it exact
    rng = np.random.default_rng(11)
    jacobian = rng.normal(size=(3, 6))
    scales = 2.0 ** np.array([-20, 3, 0, 12, -7, 30])
    plain = choose_partition(jacobian, list(range(6)), 6)
    scaled = choose_partition(jacobian * scales, list(range(6)), 6)
    assert plain.dependent == scaled.dependent
    assert plain.independent == scaled.independent


def test_partition_records_its_configuration_and_checks_other_designs():
    # the exact lift's partition is chosen at the compiled start (5 m); the condition
    # number at another design's start grows towards the singular fully raised lift
    from bondlift.scissor.presets import load_preset
    from bondlift.scissor.simulation import prepare

    prepared = prepare(load_preset("paper-2stage"))
    model = prepared.model
    partition = model.partition
    assert partition.configuration is not None and partition.parameters is not None
    assert len(partition.configuration) == len(model.full_state_names)
    assert model.partition_condition() == pytest.approx(partition.condition, rel=1e-9)
    conditions = [model.partition_condition({"initial_height": h}) for h in (5.0, 7.9, 7.99)]
    assert conditions == sorted(conditions) and conditions[-1] > 10 * conditions[0]
