"""Whole-array number formatting against Python's own formatting."""

import numpy as np
import pytest

from pystipple.output.number_text import decimal_fields, joined


def text(values, decimals=1, leading_zero=True):
    field = decimal_fields(values, decimals, leading_zero)
    return joined([field, b";"], len(values)).decode("ascii").split(";")[:-1]


def test_matches_percent_format_on_centroids():
    # dot centres are means of pixel centres: multiples of 1/4 and such, exact in binary
    rng = np.random.default_rng(3)
    values = np.concatenate([rng.integers(0, 32768 * 4, 5000) / 4.0, [0.0, 0.5, 9.75, 10.25,
                                                                       32767.5]])
    expected = [f"{v:.1f}" for v in values]
    assert text(values) == expected


def test_leading_zero_off_and_two_decimals():
    assert text(np.array([0.564, 1.0, 0.004, 12.3456]), 2, leading_zero=False) == \
        [".56", "1.00", ".00", "12.35"]
    assert text(np.array([0.564, 7.0]), 2) == ["0.56", "7.00"]


def test_widths_follow_the_largest_value_only_as_padding_never_as_text():
    assert text(np.array([3.0, 123456.5])) == ["3.0", "123456.5"]
    assert text(np.array([5.0]), 0) == ["5"]


def test_empty_and_bad_input():
    assert joined([decimal_fields(np.zeros(0)), b"x"], 0) == b""
    with pytest.raises(ValueError):
        decimal_fields(np.array([1.0, -0.5]))
    with pytest.raises(ValueError):
        decimal_fields(np.array([np.nan]))


def test_rows_join_constants_and_fields_in_order():
    x = decimal_fields(np.array([1.5, 20.0]))
    assert joined(["<a ", x, b"/>\n"], 2) == b"<a 1.5/>\n<a 20.0/>\n"
