"""A session's status and every executable's exit code."""
import pytest

from lff_common.outcome import ExitCode, SessionStatus, exit_code


def test_each_session_status_has_its_exit_code():
    assert [exit_code(s) for s in SessionStatus] == [
        ExitCode.DONE, ExitCode.NOT_AS_INTENDED, ExitCode.NOT_DONE, ExitCode.INTERRUPTED]
    assert exit_code(1) is ExitCode.DONE


def test_the_status_values_are_the_run_session_constants():
    from lff_msgs.action import RunSession
    result = RunSession.Result
    assert [result.STATUS_SUCCEEDED, result.STATUS_NO_SUCCESS, result.STATUS_FAILED,
            result.STATUS_CANCELLED] == [s.value for s in SessionStatus]


def test_an_unknown_status_is_refused():
    with pytest.raises(ValueError, match="status must be one of 1 .SUCCEEDED."):
        exit_code(9)
