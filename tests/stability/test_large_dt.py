"""Stability suite: cases/stability_large_dt.json (cases/stability.md) against the issue's pass criteria."""

import unittest

import stability_case


class LargeDt(stability_case.StabilityCase):
    scene = "stability_large_dt"


if __name__ == "__main__":
    unittest.main()
