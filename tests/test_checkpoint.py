"""checkpoint.h5: exact round trip, atomic replacement, refusals of foreign files and cases."""

import h5py
import numpy as np
import pytest

from blockwave.case import Case, CaseError
from blockwave.output.checkpoint import (
    FORMAT_VERSION,
    check_restartable,
    read_checkpoint,
    write_checkpoint,
)
from blockwave.output.runfolder import RunFolderError

CASE = 'name = "x"\n[domain]\nsize = [1.0, 1.0]\ncells = [8, 8]\n[time]\nend = 0.1\n'
STATE = {
    "flow": {"u": np.array([[1.0 / 3.0, -0.0], [2.0**-1074, 1e308]]), "t": 0.1 + 0.2, "step": 7, "dt": 1e-3},
    "contacts": {},
    "recorder": {"flags": np.array([True, False]), "empty": np.zeros((0, 2)), "sizes": {"series": 123}},
}


def test_round_trip_is_exact(tmp_path):
    path = tmp_path / "checkpoint.h5"
    write_checkpoint(path, CASE, STATE)
    checkpoint = read_checkpoint(path)
    assert checkpoint.case_text == CASE and checkpoint.time == 0.1 + 0.2 and checkpoint.step == 7
    flow = checkpoint.state["flow"]
    assert [x.hex() for x in flow["u"].ravel()] == [x.hex() for x in STATE["flow"]["u"].ravel()]
    assert flow["t"] == 0.1 + 0.2 and flow["step"] == 7 and isinstance(flow["step"], int)
    assert checkpoint.state["contacts"] == {}
    recorder = checkpoint.state["recorder"]
    assert recorder["flags"].tolist() == [True, False] and recorder["empty"].shape == (0, 2)
    assert recorder["sizes"] == {"series": 123}
    assert [p.name for p in tmp_path.iterdir()] == ["checkpoint.h5"]  # the temporary file was renamed


def test_a_failed_write_keeps_the_previous_checkpoint(tmp_path):
    path = tmp_path / "checkpoint.h5"
    write_checkpoint(path, CASE, STATE)
    with pytest.raises(TypeError):
        write_checkpoint(path, CASE, {**STATE, "bad": {"value": object()}})
    assert read_checkpoint(path).step == 7 and [p.name for p in tmp_path.iterdir()] == ["checkpoint.h5"]


def test_foreign_and_future_files_are_refused_in_one_line(tmp_path):
    path = tmp_path / "checkpoint.h5"
    with h5py.File(path, "w") as handle:
        handle.attrs["format"] = "something else"
    with pytest.raises(RunFolderError, match=r"^restart error: .*checkpoint.h5: not a blockwave checkpoint"):
        read_checkpoint(path)
    write_checkpoint(path, CASE, STATE)
    with h5py.File(path, "a") as handle:
        handle.attrs["version"] = FORMAT_VERSION + 1
    with pytest.raises(RunFolderError, match=f"format version {FORMAT_VERSION + 1}; this blockwave reads version 1$"):
        read_checkpoint(path)


def test_the_case_may_change_only_its_end(tmp_path):
    path = tmp_path / "checkpoint.h5"
    write_checkpoint(path, Case.from_text(CASE).to_toml(), STATE)
    checkpoint = read_checkpoint(path)
    check_restartable(Case.from_text(CASE, ["time.end=0.5"]), checkpoint, path)
    with pytest.raises(RunFolderError, match=r"written for domain\.cells = \[8, 8\], but the case has \[8, 16\]"):
        check_restartable(Case.from_text(CASE, ["domain.cells=[8,16]"]), checkpoint, path)
    with pytest.raises(RunFolderError, match=r"written for body = \[\], but the case has \[1 tables\]"):
        body = "[[body]]\nshape = 'disc'\nradius = 0.1\ncenter = [0.5, 0.5]\ndensity = 2.0\n"
        check_restartable(Case.from_text(CASE + body), checkpoint, path)
    with pytest.raises(CaseError, match=r"^case error: time\.end = 0\.2: must be ≥ the checkpoint's time 0\.3 s$"):
        check_restartable(Case.from_text(CASE, ["time.end=0.2"]), checkpoint, path)
