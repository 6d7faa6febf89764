"""The parameters of discovery (paper III-E), and its default candidate variables."""

from __future__ import annotations

from dataclasses import dataclass

from learner.observe.features import FEATURES, KIND, feature_index

CANDIDATES = tuple(name for name in FEATURES if KIND[name] != "speed")
"""Default candidate variables: the geometric relations (the paper's kind of state variable).
``ball_speed`` is a feature but not a default candidate: with it, discovery adds "ball at rest"
to the approach and the turn (docs/method.md, section 6)."""


@dataclass(frozen=True)
class DiscoveryConfig:
    """Parameters of the state-space and goal selection."""

    variables: tuple[str, ...] = CANDIDATES
    """Candidate variables (`CANDIDATES` by default)."""
    arrival: str = "either"
    """When a remarkable sample counts for a candidate space (`learner.discovery.arrivals`):
    ``entry``, the demonstrator has just entered the space's bin and stays; ``settle``, the
    space's variables have settled after one of them moved by a resolution since the segment
    began; ``either`` (default), by either test (docs/method.md, section 6, measures the
    three)."""
    max_size: int = 3
    """Largest candidate space (the paper's spaces have up to three variables)."""
    surrogates: int = 20
    """Circularly shifted label copies for the chance level of the information."""
    spread: float = 2.0
    """Chance level = surrogate mean + this many surrogate standard deviations."""
    min_information: float = 0.002
    """Corrected information (nats) a space needs before a module is made. The correction
    already subtracts chance plus two surrogate standard deviations, so this only guards
    against modules that explain next to nothing (a turn whose attention overlaps a kick scores
    as little as 0.002)."""
    min_recurrence: float = 0.3
    """Share of demonstrations that must reach the goal at a remarkable sample."""
    smaller_within: float = 0.1
    """A space with fewer variables wins when it scores at least (1 - this) x the best."""
    arbitrary_share: float = 0.5
    """A variable of the chosen space has role ``any`` when, of the demonstrations that arrived
    in the goal in every other variable, fewer than this share arrived in its own goal range
    too (it could be anything); otherwise ``reach`` when at least this share of the goal's
    arrivals moved it on the way in, else ``keep`` (held there all along, as the turn keeps the
    ball at the kicker)."""
    keep_noise: float = 2.0
    """A variable outside the chosen space joins the goal when the demonstrations all end the
    segment at one value of it, up to the observer's noise: the spread of the demonstrations'
    values there (one per demonstration, its median; median absolute deviation about their
    centre, circular for angles) is at most this many times its predicted noise std. It joins
    as ``reach`` if it changed on the way in (the angle to the ball at the end of the approach)
    and as ``keep`` if not (the ball at the kicker through the turn). The receiver's distance,
    different in every demonstration, does not join."""
    keep_range: float = 0.25
    """A variable outside the chosen space joins the goal only when its goal tolerance is at
    most this share of its range: held at a precision that tells the goal apart (the ball at
    the kicker: 0.03 m of a 2 m range), not merely held (the goal 5-7 m away, +- 1.5 m). A
    distance's range is its 5-95 % span over everything watched (a ball at rest nearly all the
    time has no range to tell a goal by); an angle's is the circle, so a direction the
    demonstrator held all along still joins."""
    tolerance_quantile: float = 0.97
    """The goal tolerance covers this quantile of the goal samples' distance to the centre."""
    result_quantile: float = 1.0
    """A behaviour's result region covers this quantile of the final states of the
    demonstrations that end alike (`learner.discovery.outcome.ending_alike`: the failed ones,
    a missed shot metres from the goal, lie beyond Tukey's fence, so the region need not trim
    them again). All of them: the region is centred on their median, and 0.9 of the shots'
    ends (spread across the goal mouth) left out the goals through its middle, which the
    hierarchy then scored unrewarded (docs/method.md section 7)."""
    max_modules: int = 4
    """At most this many new modules per watched behaviour."""
    seed: int = 0
    """Seed of the surrogate shifts."""

    def __post_init__(self) -> None:
        for name in self.variables:
            feature_index(name)
        if not (0 < self.min_recurrence <= 1 and 0 <= self.smaller_within < 1):
            raise ValueError("min_recurrence must be in (0, 1] and smaller_within in [0, 1)")
        if self.arrival not in ("entry", "settle", "either"):
            raise ValueError(f"arrival must be 'entry', 'settle' or 'either', got {self.arrival!r}")
        if self.surrogates < 1:
            raise ValueError(f"surrogates must be >= 1, got {self.surrogates}")
        for field in ("tolerance_quantile", "result_quantile"):
            if not 0 < getattr(self, field) <= 1:
                raise ValueError(f"{field} must be in (0, 1], got {getattr(self, field)}")
