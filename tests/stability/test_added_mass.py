"""Stability suite: cases/stability_added_mass.json (cases/stability.md) against the issue's pass criteria."""

import unittest

import stability_case


class AddedMass(stability_case.StabilityCase):
    scene = "stability_added_mass"


if __name__ == "__main__":
    unittest.main()
