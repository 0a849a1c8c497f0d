"""Stability suite: cases/stability_large_dt.json (cases/stability.md) against the issue's pass criteria."""

import unittest

from stability_case import StabilityCase


class LargeDt(StabilityCase):
    scene = "stability_large_dt"


if __name__ == "__main__":
    unittest.main()
