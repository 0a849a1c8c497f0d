"""Stability suite: cases/stability_grazing_15.json (cases/stability.md) against the issue's pass criteria."""

import unittest

from stability_case import StabilityCase


class Grazing15(StabilityCase):
    scene = "stability_grazing_15"


if __name__ == "__main__":
    unittest.main()
