"""Stability suite: cases/stability_coarse_bird.json (cases/stability.md) against the issue's pass criteria."""

import unittest

import stability_case


class CoarseBird(stability_case.StabilityCase):
    scene = "stability_coarse_bird"


if __name__ == "__main__":
    unittest.main()
