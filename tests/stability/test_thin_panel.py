"""Stability suite: cases/stability_thin_panel.json (cases/stability.md) against the issue's pass criteria."""

import unittest

import stability_case


class ThinPanel(stability_case.StabilityCase):
    scene = "stability_thin_panel"


if __name__ == "__main__":
    unittest.main()
