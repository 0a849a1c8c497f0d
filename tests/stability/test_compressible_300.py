"""Stability suite: cases/stability_compressible_300.json (cases/stability.md) against the issue's pass criteria."""

import unittest

import stability_case


class Compressible300(stability_case.StabilityCase):
    scene = "stability_compressible_300"


if __name__ == "__main__":
    unittest.main()
