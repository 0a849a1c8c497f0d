"""Stability suite: cases/stability_impact_300.json (cases/stability.md) against the issue's pass criteria."""

import unittest

from stability_case import StabilityCase


class Impact300(StabilityCase):
    scene = "stability_impact_300"


if __name__ == "__main__":
    unittest.main()
