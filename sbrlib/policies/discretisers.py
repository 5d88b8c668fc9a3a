"""Discretisers and table policies: from an observation to a state index, and from a Q table to an
action.

A tabular learner (:mod:`sbrlib.learners.qlearning`) needs a finite set of states. A *discretiser*
is any callable ``discretiser(observation) -> state index`` in ``range(discretiser.n_states)``; the
ones here also have a ``spec()`` (name and settings) so that a Q table can be saved with the
discretiser it was learned with. The ball-chase ones read the env's default ("absolute") observation
``(robot x, y, heading, ball x, y, vx, vy)`` of ``sbrlib/BallChase-v0``; :class:`Grid` cuts any
bounded box (e.g. gymnasium's CartPole-v1) into cells.

- :class:`BallQuadrant`: the report's Q1 states, where the ball lies seen from the heading:
  0 in front, 1 behind, 2 to the left, 3 to the right (90 degree sectors); ``as_printed=True``
  computes the angle as the report's code prints it (degrees minus radians).
- :class:`BallSideAndVelocity`: the report's Q2 states, 5 position bins x 3 x 3 ball-velocity bins.
- :class:`BearingDistance`: the ball's bearing in the robot's frame in equal sectors, times
  distance bins; for the moving ball optionally times bins of the ball's velocity across the line
  of sight (which way it is slipping past).

A table policy (:class:`sbrlib.policies.tables.TablePolicy`) saves its discretiser's ``spec()``
with its Q table and rebuilds it with :func:`from_spec`.
"""

from __future__ import annotations

import math
from bisect import bisect_right

import numpy as np

from sbrlib.core.validation import require_count, require_finite, require_flag, require_number
from sbrlib.worlds.omni import PARAMS, relative_view

_BALLCHASE_SIZE = 7  # the absolute observation of sbrlib/BallChase-v0


def _unpack(observation) -> list[float]:
    """The 7 numbers of BallChase-v0's absolute observation as Python floats."""
    if type(observation) is np.ndarray and observation.dtype.kind == "f":  # the env's, fast
        values = observation.tolist()
        good = len(values) == _BALLCHASE_SIZE and all(map(math.isfinite, values))
    else:
        try:
            values, good = require_finite("", observation, (_BALLCHASE_SIZE,)).tolist(), True
        except ValueError:
            good = False
    if not good:
        raise ValueError(f"expected the 7 finite numbers of BallChase-v0's absolute observation "
                         f"(robot x, y, heading, ball x, y, vx, vy), got {observation!r}")
    return values


class BallQuadrant:
    """The report's Q1 states: the bearing of the ball, ``atan2(dy, dx) - heading``, in four
    90 degree sectors: 0 in front (within 45 degrees of the heading), 1 behind, 2 to the left,
    3 to the right. The sector edges are not in the report's excerpt (it stops after the angle)
    and are assumed.

    Args:
        as_printed: compute the angle as the report's line does, ``math.degrees(math.atan2(dy,
            dx)) - theta``, with theta the heading in radians (the unit the report's Q2 code
            feeds to ``np.cos``) and nothing wrapped: the heading then moves the angle by at most
            a few degrees, so the state is where the ball lies *in the arena*, not as seen from
            the robot. False (default): the bearing the report describes, heading subtracted in
            the same unit and wrapped into [-180, 180).
    """

    n_states = 4

    def __init__(self, as_printed: bool = False):
        self.as_printed = require_flag("as_printed", as_printed)

    def __call__(self, observation) -> int:
        x, y, heading, bx, by = _unpack(observation)[:5]
        angle = math.degrees(math.atan2(by - y, bx - x))
        if self.as_printed:
            angle -= heading  # degrees minus radians, as printed
        else:
            angle = (angle - math.degrees(heading) + 180.0) % 360.0 - 180.0
        if -45.0 <= angle < 45.0:
            return 0
        if 45.0 <= angle < 135.0:
            return 2
        if -135.0 <= angle < -45.0:
            return 3
        return 1

    def spec(self) -> dict:
        return {"kind": "BallQuadrant", "as_printed": self.as_printed}


class BallSideAndVelocity:
    """The report's Q2 states, its code transcribed: ``position * 9 + vx_bin * 3 + vy_bin``.

    Position, from the ball's coordinates in the robot's frame (x_rel forward, y_rel to the left,
    the report's ``relative_position_rotated``): 0 if y_rel > 0 and |x_rel| < robot radius (the
    report calls it "directly in front", but in its own frame that is a 30 cm strip to the robot's
    *left*), else 1 / 2 for y_rel > 0 with x_rel < 0 / >= 0, 3 / 4 for y_rel <= 0 with x_rel < 0 /
    >= 0: five bins (the report's text says four). Velocity: the ball's *world-frame* vx and vy
    (not turned into the robot's frame, whatever the text says), each 0 if >= 0.5 m/s, 1 if in
    [-0.5, 0.5), 2 if < -0.5.
    """

    n_states = 45

    def __init__(self, robot_radius: float = PARAMS.robot_radius):
        self.robot_radius = require_number("robot_radius", robot_radius, 0.0, include_low=False)

    def __call__(self, observation) -> int:
        x_rel, y_rel, _, _ = relative_view(_unpack(observation))
        if y_rel > 0 and abs(x_rel) < self.robot_radius:
            position = 0
        elif y_rel > 0:
            position = 1 if x_rel < 0 else 2
        else:
            position = 3 if x_rel < 0 else 4
        vx, vy = _unpack(observation)[5:]
        return position * 9 + _report_velocity_bin(vx) * 3 + _report_velocity_bin(vy)

    def spec(self) -> dict:
        return {"kind": "BallSideAndVelocity", "robot_radius": self.robot_radius}


def _report_velocity_bin(v: float) -> int:
    return 0 if v >= 0.5 else (1 if v >= -0.5 else 2)


class BearingDistance:
    """The ball as the robot sees it: bearing sector x distance bin (x crossing-velocity bin).

    Args:
        bearings: number of equal bearing sectors; sector 0 is centred on the heading, sector k on
            k * 360 / bearings degrees counter-clockwise (to the left).
        distance_edges: increasing distances (m) between the distance bins: ``len + 1`` bins.
        crossing_edges: None, or increasing speeds (m/s) between bins of the ball's velocity
            across the line of sight (positive: the ball slips past to the robot's left, as seen
            from the robot); ``len + 1`` bins. None for a fixed ball.

    ``n_states = bearings * (len(distance_edges) + 1) * (len(crossing_edges) + 1 or 1)``.
    """

    def __init__(self, bearings: int = 12, distance_edges=(0.5, 1.0, 2.0),
                 crossing_edges=None):
        self.bearings = require_count("bearings", bearings)
        self.distance_edges = _increasing("distance_edges", distance_edges)
        self.crossing_edges = None if crossing_edges is None else \
            _increasing("crossing_edges", crossing_edges)
        self._crossing_bins = 1 if crossing_edges is None else len(self.crossing_edges) + 1
        self._sector = 2 * math.pi / bearings
        self.n_states = bearings * (len(self.distance_edges) + 1) * self._crossing_bins

    def __call__(self, observation) -> int:
        forward, left, v_forward, v_left = relative_view(_unpack(observation))
        bearing = math.atan2(left, forward)
        sector = int(math.floor(bearing / self._sector + 0.5)) % self.bearings
        distance = math.hypot(forward, left)
        ring = bisect_right(self.distance_edges, distance)  # edges at or below the distance
        state = sector * (len(self.distance_edges) + 1) + ring
        if self.crossing_edges is None:
            return state
        # the ball's velocity across the line of sight: its component along (-sin b, cos b)
        crossing = (-left * v_forward + forward * v_left) / distance if distance > 0 else 0.0
        return state * self._crossing_bins + bisect_right(self.crossing_edges, crossing)

    def spec(self) -> dict:
        return {"kind": "BearingDistance", "bearings": self.bearings,
                "distance_edges": list(self.distance_edges),
                "crossing_edges": None if self.crossing_edges is None else
                list(self.crossing_edges)}


class Grid:
    """Any bounded box cut into a grid: ``bins[i]`` equal cells between ``low[i]`` and ``high[i]``
    in dimension i (values outside are clipped to the first or last cell); the state is the cell's
    index in C order. E.g. CartPole-v1 with ``low=(-2.4, -3, -0.21, -3.5)``,
    ``high=(2.4, 3, 0.21, 3.5)``, ``bins=(3, 3, 6, 3)``: 162 states."""

    def __init__(self, low, high, bins):
        self.low, self.high = (np.asarray(v, dtype=float) for v in (low, high))
        self.bins = tuple(require_count(f"bins[{i}]", b) for i, b in enumerate(bins))
        if not (self.low.ndim == 1 and self.low.shape == self.high.shape == (len(self.bins),)):
            raise ValueError(f"low, high and bins need one entry per dimension, got shapes "
                             f"{self.low.shape}, {self.high.shape}, {len(self.bins)}")
        if not (np.all(np.isfinite(self.low)) and np.all(np.isfinite(self.high))
                and np.all(self.high > self.low)):
            raise ValueError("every dimension needs finite low < high")
        self.n_states = int(np.prod(self.bins))

    def __call__(self, observation) -> int:
        x = require_finite("the observation", observation, self.low.shape)
        cells = ((x - self.low) / (self.high - self.low) * self.bins).astype(int)
        return int(np.ravel_multi_index(np.clip(cells, 0, np.array(self.bins) - 1), self.bins))

    def spec(self) -> dict:
        return {"kind": "Grid", "low": self.low.tolist(), "high": self.high.tolist(),
                "bins": list(self.bins)}


def _increasing(name: str, edges) -> tuple[float, ...]:
    edges = tuple(require_number(f"{name}[{i}]", e) for i, e in enumerate(edges))
    if not edges or any(b <= a for a, b in zip(edges, edges[1:], strict=False)):
        raise ValueError(f"{name} must be a non-empty increasing list of finite numbers, got "
                         f"{edges!r}")
    return edges


DISCRETISERS = {cls.__name__: cls for cls in (BallQuadrant, BallSideAndVelocity, BearingDistance,
                                              Grid)}


def from_spec(spec: dict):
    """The discretiser a ``spec()`` describes.

    Raises:
        ValueError: an unknown kind, or settings that kind refuses or does not take.
    """
    if not isinstance(spec, dict):
        raise ValueError(f"a discretiser spec is a dict, got {spec!r}")
    settings = dict(spec)
    kind = settings.pop("kind", None)
    if not isinstance(kind, str) or kind not in DISCRETISERS:
        raise ValueError(f"unknown discretiser {kind!r}; known: {sorted(DISCRETISERS)}")
    try:
        return DISCRETISERS[kind](**settings)
    except TypeError as error:  # a setting it does not take
        raise ValueError(f"a {kind} discretiser cannot be made from {settings}: {error}") from None
