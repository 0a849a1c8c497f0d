"""Stability suite: cases/stability_leading_edge.json (cases/stability.md) against the issue's pass criteria."""

import unittest

import stability_case


class LeadingEdge(stability_case.StabilityCase):
    scene = "stability_leading_edge"


if __name__ == "__main__":
    unittest.main()
