"""One-line messages: folded, elided in the middle, at most the line width."""

from blockwave.messages import LINE_WIDTH, failure_line, one_line


def test_a_short_text_is_only_folded_onto_one_line():
    assert one_line("a\n  b\tc") == "a b c"


def test_a_long_text_keeps_its_head_and_tail_within_the_width():
    text = "[" + ", ".join(str(k) for k in range(10_000)) + "]"
    line = one_line(text, 60)
    assert len(line) == 60 and line.startswith("[0, 1, 2") and line.endswith("9998, 9999]") and " … " in line


def test_a_failure_names_the_exception_its_message_and_when():
    line = failure_line(ZeroDivisionError("float division by zero"), 0.0125, 13)
    assert line == "ZeroDivisionError: float division by zero at t = 0.0125 s, step 13"
    long = failure_line(ValueError("x" * 5000 + "\nmore"), 1.0, 2)
    assert len(long) <= LINE_WIDTH and long.startswith("ValueError: xxx") and long.endswith("at t = 1 s, step 2")
    assert failure_line(MemoryError()) == "MemoryError"
