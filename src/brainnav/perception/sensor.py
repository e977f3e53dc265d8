"""The sensor model: imperfect senses for evaluation, around the simulator's exact sightings.

``SensorPerceiver(inner, model, seed)`` degrades the simulator's truth (each view's object
sightings) the way a camera and detector do, then hands it to ``inner`` (the ground-truth
perceiver, or any perceiver that reads the truth), so labels, colours and names are made in
one place. Evaluation uses it by default (``brainnav eval``; ``--perfect-perception`` turns it
off); ``brainnav run`` is exact unless ``--sensor-model`` (or ``[noise] sensor = true``).

What the model changes, with the defaults of :class:`SensorModel`:

- **detection** depends on the object's visible size, its share of sample points in view and
  unoccluded (``visible_fraction``, which is also how occlusion enters) over its distance: a
  logistic in ``visible_fraction / distance`` with its midpoint at ``detect_midpoint`` (0.04:
  a fully visible object at 25 m, a quarter of one at 6 m) and at most ``detect_max`` (0.97);
- **range**: detection fades linearly from ``full_range`` (6 m) to zero at ``max_range``
  (10 m, the ground-truth perceiver's limit);
- **distance noise** grows with range: a Gaussian of standard deviation
  ``distance_sigma + distance_sigma_per_m * d`` (3 cm + 4 % of the distance);
- **bearing noise**: a Gaussian of ``bearing_sigma`` degrees (2 deg).

Free distances stay exact (a depth sensor's or the navigation graph's), so the depth veto
still has nothing to add and the simulator need not render depth for it. Odometry drift is the
simulator's (``SimConfig.odometry_translation_noise`` / ``odometry_rotation_noise``), switched
on with the sensor model at :data:`DRIFT_TRANSLATION` and :data:`DRIFT_ROTATION` unless the
robot's config sets them.

Every draw comes from a generator keyed by (seed, call), so the same episode seed and the same
observations give the same errors, whatever else runs in the process.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import TYPE_CHECKING

import numpy as np

from brainnav.types import ObjectSighting, Observation, Perception, SimTruth, ViewTruth

if TYPE_CHECKING:
    from brainnav.interfaces import Perceiver

#: Odometry drift of the sensor model: std of the relative error of each move (3 %) and std,
#: degrees, of the error of each turn (1.5 deg), the order of a small wheeled base's.
DRIFT_TRANSLATION = 0.03
DRIFT_ROTATION = 1.5


@dataclass(frozen=True, slots=True)
class SensorModel:
    """The sensor model's parameters (see the module doc for what each does)."""

    detect_max: float = 0.97  # the best chance to detect an object in plain view
    detect_midpoint: float = 0.04  # visible fraction per metre at which detection is 50 %
    detect_width: float = 0.012  # the logistic's width, visible fraction per metre
    full_range: float = 6.0  # metres: nearer, range does not lower detection
    max_range: float = 10.0  # metres: nothing farther is detected
    distance_sigma: float = 0.03  # metres of distance noise at any range
    distance_sigma_per_m: float = 0.04  # metres of distance noise per metre of range
    bearing_sigma: float = 2.0  # degrees of bearing noise

    def __post_init__(self) -> None:
        if not 0.0 <= self.detect_max <= 1.0:
            raise ValueError(f"detect_max is a probability, not {self.detect_max}")
        if not 0.0 < self.full_range <= self.max_range:
            raise ValueError("full_range must be positive and at most max_range")
        if min(self.detect_midpoint, self.detect_width, self.distance_sigma,
               self.distance_sigma_per_m, self.bearing_sigma) < 0:
            raise ValueError("the sensor model's sizes must be 0 or more")

    def detection(self, visible_fraction: float, distance: float) -> float:
        """The chance a sighting of this visible fraction at this distance is detected."""
        size = visible_fraction / max(distance, 0.25)  # visible share per metre: apparent size
        width = max(self.detect_width, 1e-9)
        chance = self.detect_max / (1.0 + math.exp(-(size - self.detect_midpoint) / width))
        if distance > self.full_range:
            chance *= max(0.0, (self.max_range - distance) / (self.max_range - self.full_range)
                          if self.max_range > self.full_range else 0.0)
        return chance

    def distance_std(self, distance: float) -> float:
        return self.distance_sigma + self.distance_sigma_per_m * distance


class SensorPerceiver:
    """Wraps a perceiver that reads the simulator's truth and degrades that truth first."""

    def __init__(self, inner: Perceiver, model: SensorModel | None = None,
                 seed: int = 0) -> None:
        self.inner = inner
        self.model = model or SensorModel()
        self.seed = seed
        self.name = f"{inner.name}+sensor"
        self.requires = inner.requires
        self._calls = 0

    def perceive(self, observation: Observation) -> Perception:
        call = self._calls
        self._calls += 1
        if observation.truth is None:  # the inner perceiver says why it cannot go on
            return self.inner.perceive(observation)
        truth = observation.truth
        # one generator per call: reproducible, and cheap enough for every step of an eval
        rng = np.random.default_rng([self.seed, call, 0x5E45])
        views = tuple(replace(view, objects=self._sensed(view, rng),
                              sight=self._sight(view, rng)) for view in truth.views)
        sensed = SimTruth(views=views, instance_names=truth.instance_names)
        return self.inner.perceive(replace(observation, truth=sensed))

    def _sensed(self, view: ViewTruth, rng: np.random.Generator) -> tuple[ObjectSighting, ...]:
        model = self.model
        kept = []
        for sighting in view.objects:
            if rng.random() >= model.detection(sighting.visible_fraction, sighting.distance):
                continue
            distance = sighting.distance + float(rng.normal(0.0, model.distance_std(
                sighting.distance)))
            bearing = sighting.bearing + float(rng.normal(0.0, model.bearing_sigma))
            kept.append(replace(sighting, distance=round(max(distance, 0.0), 3),
                                bearing=round(bearing, 2)))
        kept.sort(key=lambda s: s.distance)
        return tuple(kept)

    def _sight(self, view: ViewTruth, rng: np.random.Generator) -> tuple[tuple[float, float],
                                                                          ...]:
        """The view's sight rays with the same range noise as a distance (a depth camera's
        columns are no more exact than its distances)."""
        model = self.model
        return tuple((bearing, distance if not math.isfinite(distance) else round(max(
            distance + float(rng.normal(0.0, model.distance_std(distance))), 0.0), 3))
            for bearing, distance in view.sight)


__all__ = ["DRIFT_ROTATION", "DRIFT_TRANSLATION", "SensorModel", "SensorPerceiver"]
