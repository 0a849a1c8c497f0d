"""Stability suite: cases/stability_grazing_15.json (cases/stability.md) against the issue's pass criteria."""

import unittest

import stability_case


class Grazing15(stability_case.StabilityCase):
    scene = "stability_grazing_15"


if __name__ == "__main__":
    unittest.main()
