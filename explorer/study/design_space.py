"""Sampled design spaces: space-filling samples of the robot parameters a grid may vary.

A study gives either a cartesian ``grid`` or a ``design_space``: ranges of the same keys
(:data:`.schema.GRID_KEYS`) and a sampling scheme. The designs are drawn once, when the
study is loaded, from the study file alone (scheme, sample count, seed), so the same file
gives the same designs on every machine with the same scipy and SALib versions (the
manifest records both):

- ``sobol``: scrambled Sobol' points (``scipy.stats.qmc.Sobol``), a power of 2 of them so
  that the sequence keeps its balance;
- ``lhs``: a Latin hypercube (``scipy.stats.qmc.LatinHypercube``);
- ``random``: independent uniform points (``numpy.random.default_rng``), the baseline the
  other two improve on;
- ``saltelli``: Saltelli's extension of a Sobol' sequence (``SALib.sample.sobol``), from
  which Sobol' first-order and total indices can be estimated; ``samples`` is Saltelli's base
  N and the study solves N (2 D + 2) designs (second-order terms included).

Every scheme draws points on the unit cube and scales them to ``[min, max]`` per parameter
(docs/physics.md §11).
"""

from __future__ import annotations

import hashlib
from dataclasses import dataclass

import numpy as np

__all__ = ["SAMPLINGS", "DesignSpace", "design_count"]

SAMPLINGS = ("sobol", "lhs", "random", "saltelli")


def design_count(sampling: str, samples: int, dimensions: int) -> int:
    """Return the number of designs a scheme gives (Saltelli's N (2 D + 2); else ``samples``)."""
    return samples * (2 * dimensions + 2) if sampling == "saltelli" else samples


@dataclass(frozen=True)
class DesignSpace:
    """A sampled design space: ``parameters`` ``((key, min, max), ...)`` in file order.

    ``values`` is the (designs, parameters) array of the sampled designs in the parameters'
    units (row ``design_id``), drawn by :meth:`draw`.
    """

    sampling: str
    samples: int
    seed: int
    parameters: tuple
    values: np.ndarray

    @classmethod
    def draw(cls, sampling: str, samples: int, seed: int, parameters) -> DesignSpace:
        """Sample the space: the designs of ``sampling`` over ``parameters``."""
        parameters = tuple((str(k), float(lo), float(hi)) for k, lo, hi in parameters)
        unit = unit_sample(sampling, samples, seed, len(parameters))
        lower = np.array([lo for _, lo, _ in parameters])
        upper = np.array([hi for _, _, hi in parameters])
        values = lower + unit * (upper - lower)
        values.setflags(write=False)
        return cls(sampling, int(samples), int(seed), parameters, values)

    @property
    def keys(self) -> tuple:
        """Parameter names in file order."""
        return tuple(k for k, _, _ in self.parameters)

    @property
    def problem(self) -> dict:
        """The SALib problem of this space (names and bounds)."""
        return {"num_vars": len(self.parameters), "names": list(self.keys),
                "bounds": [[lo, hi] for _, lo, hi in self.parameters]}

    def __len__(self) -> int:
        return len(self.values)

    def describe(self) -> dict:
        """JSON-able description (manifest, study.json)."""
        digest = hashlib.sha256(np.ascontiguousarray(self.values, dtype="<f8").tobytes())
        return {"sampling": self.sampling, "samples": self.samples, "seed": self.seed,
                "designs": len(self),
                "parameters": [[k, lo, hi] for k, lo, hi in self.parameters],
                "values_sha256": digest.hexdigest()}


def unit_sample(sampling: str, samples: int, seed: int, dimensions: int) -> np.ndarray:
    """Draw the scheme's points on the unit cube: (designs, dimensions) in [0, 1)."""
    rng = np.random.default_rng(seed)
    if sampling == "sobol":
        from scipy.stats import qmc

        return qmc.Sobol(dimensions, scramble=True, rng=rng).random(samples)
    if sampling == "lhs":
        from scipy.stats import qmc

        return qmc.LatinHypercube(dimensions, rng=rng).random(samples)
    if sampling == "random":
        return rng.random((samples, dimensions))
    if sampling == "saltelli":
        from SALib.sample import sobol as saltelli

        problem = {"num_vars": dimensions, "names": [f"x{j}" for j in range(dimensions)],
                   "bounds": [[0.0, 1.0]] * dimensions}
        return saltelli.sample(problem, samples, calc_second_order=True, seed=seed)
    raise ValueError(f"unknown sampling {sampling!r} (allowed: {', '.join(SAMPLINGS)})")
