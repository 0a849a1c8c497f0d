"""Stability suite: cases/stability_impact_300.json (cases/stability.md) against the issue's pass criteria."""

import unittest

import stability_case


class Impact300(stability_case.StabilityCase):
    scene = "stability_impact_300"


if __name__ == "__main__":
    unittest.main()
