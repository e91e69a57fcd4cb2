"""Shared fixtures: the generated scans several tests score against their truth, made once."""

import pytest

import scanfit


@pytest.fixture(scope="session")
def panel_mesh():
    """The C++ smoothing tests' panel: generate's defaults (200k vertices, noise 0.05 mm), a mesh."""
    return scanfit.generate("panel", mesh=True)


@pytest.fixture(scope="session")
def panel_cloud():
    """The C++ point-segmentation test's panel: 200k points, noise 0.05 mm."""
    return scanfit.generate("panel", n=200000, noise=0.05)


@pytest.fixture(scope="session")
def small_panel():
    """A panel small enough for the tests of plumbing rather than figures."""
    return scanfit.generate("panel", n=20000, mesh=True)
