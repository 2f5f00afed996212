"""Case sources: shipped cases, case files, TOML syntax errors."""

import pytest

from blockwave.case import Case, CaseError, shipped_cases
from case_texts import MINIMAL, error_of


def test_every_shipped_case_loads_and_has_a_description():
    cases = shipped_cases()
    assert "dam-break" in cases
    for name, description in cases.items():
        assert Case.load(name).name == name
        assert description and "\n" not in description


def test_load_from_a_path(tmp_path):
    path = tmp_path / "mine.toml"
    path.write_text(MINIMAL)
    assert Case.load(path).name == "minimal"
    assert Case.load(str(path), ["time.end=2"]).time.end == 2.0


def test_unknown_source_lists_the_shipped_cases():
    with pytest.raises(CaseError, match=r'case = "no-such-case": no such file, nor a shipped case \(.*dam-break'):
        Case.load("no-such-case")


def test_a_folder_is_named_as_a_folder_and_a_run_folder_points_to_restart(tmp_path):
    with pytest.raises(CaseError, match=r'^case error: case = ".*": is a folder, not a case file$'):
        Case.load(tmp_path)
    (tmp_path / "case.toml").write_text(MINIMAL)
    with pytest.raises(
        CaseError, match=r"is a folder, not a case file \(to continue the run in it: blockwave run --restart DIR\)$"
    ):
        Case.load(tmp_path)


def test_toml_syntax_error_gives_the_line():
    assert error_of(MINIMAL + "cfl = = 0.3\n").startswith(
        "case error: case: line 8, column 7: invalid TOML (Invalid value)"
    )
    assert "line 3" in error_of('name = "x"\n\nsize = \n')


def test_nesting_deeper_than_a_case_needs_is_one_line():
    """A 1000-deep array (the parser's own recursion) and a 5000-part dotted key, in the
    file or in --set, are refused before anything recurses over them."""
    deep = MINIMAL + "[output]\ngauges = " + "[" * 1000 + "]" * 1000 + "\n"
    assert error_of(deep) == "case error: case: invalid TOML (nested too deeply; at most 16 levels)"
    dotted = ".".join(["a"] * 5000)
    expected = "case error: time." + ".".join(["a"] * 16) + ": nested 17+ levels deep; a case nests at most 16"
    assert error_of(MINIMAL.replace("[time]", f"[time]\n{dotted} = 1")) == expected
    assert error_of(MINIMAL, [f"time.{dotted}=1"]) == expected
