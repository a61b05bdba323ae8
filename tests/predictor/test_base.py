"""predictor.base: the validation vocabulary every package uses (``check_positive``,
``check_nonneg``) refuses what ``float()`` would silently take."""

from __future__ import annotations

import math

import numpy as np
import pytest

from predictor.base import check_nonneg, check_positive


@pytest.mark.parametrize("value", [True, False, np.bool_(True), "2", b"2", None, [1.0], "nan"])
def test_checks_refuse_non_numbers_naming_the_setting(value):
    for check in (check_positive, check_nonneg):
        with pytest.raises(ValueError, match=r"^speed_kn must be a number"):
            check("speed_kn", value)


@pytest.mark.parametrize("value", [math.inf, -math.inf, math.nan, -1.0, -1e-300])
def test_checks_refuse_non_finite_and_negative_values(value):
    for check in (check_positive, check_nonneg):
        with pytest.raises(ValueError, match="speed_kn must be a finite number"):
            check("speed_kn", value)


def test_zero_is_non_negative_but_not_positive():
    assert check_nonneg("x", 0) == 0.0
    with pytest.raises(ValueError, match="x must be a finite number > 0, got 0"):
        check_positive("x", 0)


def test_numbers_come_back_as_floats():
    for value in (2, 2.5, np.float32(0.5), np.int64(3)):
        out = check_positive("x", value)
        assert type(out) is float and out == float(value)
