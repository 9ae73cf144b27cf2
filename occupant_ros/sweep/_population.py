"""Occupant populations (config/population.yaml): body size drawn by sex, for a design's
``body: {population: NAME}``.

Per sex, (stature, ln mass) is bivariate normal: stature = m_s + s_s z1 and
ln mass = ln(median mass) + s_l (r z1 + sqrt(1 - r^2) z2) for independent standard
normals (z1, z2), r the correlation of stature and ln mass. |z| is the Mahalanobis
distance of the body from the sex's mean, so the truncation rule -- a pair with
|z| > truncation_radius is redrawn -- keeps the same ellipse of the population for
either sex, and the pair (z1, z2) of a draw does not depend on the sex it is applied
to (draw d of a design is the same percentile of a woman and of a man). The loader
refuses a population whose ellipse reaches outside the bodies the model accepts
(config.SCHEMA's body.stature and body.mass, config.BMI_RANGE), so no drawn body is
refused later.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from ..config import BMI_RANGE, SCHEMA
from ..errors import ConfigError, quote, quote_names
from ..loading import read_yaml
from ..paths import config_dir

SEXES = ("female", "male")
SEX_KEYS = {"stature_mean": "m", "stature_sd": "m", "mass_median": "kg", "mass_log_sd": "-", "correlation": "-"}
MAX_REDRAWS = 1000  # rounds of redrawing before a population is called degenerate (p(|z| > 3.5) = 0.2 %)
EDGE_POINTS = 3600  # points of the truncation ellipse's edge the range check evaluates


@dataclass(frozen=True)
class SexSize:
    """One sex's body-size distribution [m, kg, -]."""

    stature_mean: float
    stature_sd: float
    mass_median: float
    mass_log_sd: float
    correlation: float

    def bodies(self, z: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(stature [m], mass [kg]) of standard-normal pairs z (N, 2)."""
        stature = self.stature_mean + self.stature_sd * z[:, 0]
        r = self.correlation
        ln_mass = math.log(self.mass_median) + self.mass_log_sd * (r * z[:, 0] + math.sqrt(1.0 - r * r) * z[:, 1])
        return stature, np.exp(ln_mass)


@dataclass(frozen=True)
class Population:
    name: str
    truncation_radius: float
    sexes: dict[str, SexSize]

    def normals(self, rng: np.random.Generator, n: int) -> np.ndarray:
        """n standard-normal pairs (n, 2) within the truncation radius: rng.standard_normal((n, 2)),
        then the pairs outside redrawn in row order, rng.standard_normal((k, 2)), until none is."""
        z = rng.standard_normal((n, 2))
        for _ in range(MAX_REDRAWS):
            out = np.flatnonzero(np.einsum("ij,ij->i", z, z) > self.truncation_radius ** 2)
            if not len(out):
                return z
            z[out] = rng.standard_normal((len(out), 2))
        raise ConfigError(f"population {quote(self.name)}: draws keep falling outside the truncation radius")

    def bodies(self, z: np.ndarray, sex: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(stature [m], mass [kg]) (N,) of pairs z (N, 2) for the sexes sex (N,) (names of SEXES)."""
        stature, mass = np.empty(len(z)), np.empty(len(z))
        for name, size in self.sexes.items():
            mask = np.asarray(sex == name, dtype=bool)
            stature[mask], mass[mask] = size.bodies(z[mask])
        return stature, mass


def _leaf(where: str, node, unit: str, lo: float, hi: float) -> float:
    if not isinstance(node, dict) or set(node) != {"value", "unit", "source"} or node["unit"] != unit \
            or not str(node["source"]).strip():
        raise ConfigError(f"{where}: expected {{value, unit: {unit}, source}}")
    v = node["value"]
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not lo <= float(v) <= hi:
        raise ConfigError(f"{where}: {quote(v)} is not a number in [{lo:g}, {hi:g}] {unit}")
    return float(v)


LIMITS = {"stature_mean": (1.3, 2.2), "stature_sd": (0.0, 0.5), "mass_median": (30.0, 200.0),
          "mass_log_sd": (0.0, 1.0), "correlation": (-0.99, 0.99)}


def parse_populations(tree, where: str = "population.yaml") -> dict[str, Population]:
    """Validated populations (ConfigError naming the key)."""
    if not isinstance(tree, dict) or not tree:
        raise ConfigError(f"{where}: expected a mapping of populations")
    out = {}
    for name, entry in tree.items():
        w = f"{where}: {quote(name, bare=True)}"
        if not isinstance(entry, dict) or set(entry) != {"description", "truncation_radius", *SEXES}:
            raise ConfigError(f"{w}: needs description, truncation_radius, {', '.join(SEXES)}")
        radius = _leaf(f"{w}.truncation_radius", entry["truncation_radius"], "-", 1.0, 5.0)
        sexes = {}
        for sex in SEXES:
            node = entry[sex]
            if not isinstance(node, dict) or set(node) != set(SEX_KEYS):
                raise ConfigError(f"{w}.{sex}: needs {', '.join(SEX_KEYS)}")
            sexes[sex] = SexSize(**{k: _leaf(f"{w}.{sex}.{k}", node[k], unit, *LIMITS[k])
                                    for k, unit in SEX_KEYS.items()})
        pop = Population(str(name), radius, sexes)
        _check_range(pop, w)
        out[str(name)] = pop
    return out


def _check_range(pop: Population, where: str) -> None:
    """Refuse a population whose truncation ellipse holds bodies the model refuses."""
    a = np.linspace(0.0, 2.0 * math.pi, EDGE_POINTS, endpoint=False)
    edge = pop.truncation_radius * np.column_stack([np.cos(a), np.sin(a)])
    ranges = {"stature": (SCHEMA["body.stature"].lo, SCHEMA["body.stature"].hi, "m"),
              "mass": (SCHEMA["body.mass"].lo, SCHEMA["body.mass"].hi, "kg"),
              "body mass index": (*BMI_RANGE, "kg/m^2")}
    for sex, size in pop.sexes.items():
        stature, mass = size.bodies(edge)
        for what, values in (("stature", stature), ("mass", mass), ("body mass index", mass / stature ** 2)):
            lo, hi, unit = ranges[what]
            if values.min() < lo or values.max() > hi:
                raise ConfigError(f"{where}.{sex}: the truncation ellipse reaches {what} {values.min():.3g}-"
                                  f"{values.max():.3g} {unit}, outside the model's [{lo:g}, {hi:g}]")


@lru_cache(maxsize=1)
def populations() -> dict[str, Population]:
    path = config_dir() / "population.yaml"
    return parse_populations(read_yaml(path), path.name)


def population(name: str) -> Population:
    table = populations()
    if name not in table:
        raise ConfigError(f"population {quote(name)} is not in config/population.yaml ({quote_names(table)})")
    return table[name]


__all__ = ["SEXES", "Population", "SexSize", "parse_populations", "population", "populations"]
