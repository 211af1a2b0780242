"""A short pass of the file fuzzer (tests/fuzz/): mutated OBJ, PLY, STL,
OFF, GLB and glTF files through load, feature_edges, draw and write_svg,
and some through the ``linegeo draw`` command.  Every case must end in a
drawing or a LinegeoError, with no numpy warning on the way; a crash in C
ends the test process.  ``make sanitize`` runs the long pass (10,000
cases) with the extensions built under ASan and UBSan."""

import collections
import sys
import warnings
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent))
from fuzz import harness, mutations, run  # noqa: E402

CASES = 400
CLI_CASES = 8


def test_every_seed_file_draws(tmp_path):
    """The unmutated seeds are valid files of every format: the fuzzer
    starts from meshes that draw."""
    for name, suffix, data in mutations.seeds():
        case = mutations.Case(-1, name, suffix, data, (), True, False, 30.0, "omit")
        assert harness.run_case(case, tmp_path) == "ok", name + suffix


@pytest.mark.parametrize("block", range(4))
def test_mutated_files_end_in_a_drawing_or_a_linegeo_error(tmp_path, block):
    outcomes = collections.Counter()
    with warnings.catch_warnings():
        warnings.simplefilter("error", RuntimeWarning)
        for n in range(block, CASES, 4):
            case = mutations.case(0, n)
            try:
                outcomes[harness.run_case(case, tmp_path)] += 1
            except Exception as exc:
                raise AssertionError(f"{case.describe()}: {type(exc).__name__}: {exc}") from exc
    assert outcomes["ok"] > 0 and outcomes["MeshError"] > 0, outcomes  # both kinds of ending are reached


@pytest.mark.parametrize("n", range(0, 25 * CLI_CASES, 25))
def test_the_command_prints_one_line_or_draws(tmp_path, n):
    case = mutations.case(0, n)
    wrong = run._cli_case(case, tmp_path)
    assert wrong is None, f"{case.describe()}: {wrong}"


def test_cases_replay_exactly():
    """A case is its number: a failure in a long run replays from it."""
    assert mutations.case(3, 41) == mutations.case(3, 41)
    assert len({mutations.case(3, n).data for n in range(40)}) >= 30  # and the numbers give different files
