"""How noisy each demonstrator-centric variable is, sample by sample, from the observer's camera.

The attention model compares a local linear fit's residual variance with the variable's noise
(`learner.observe.attention`), so it needs the noise level. A single global level per variable is
wrong here: the noise of a derived variable depends on the geometry. The angle from the demonstrator
to the ball is the direction of a 0.4 m vector when the demonstrator is at the ball, but of a 3 m
vector during its approach, so the same camera noise makes it 7 times noisier at contact. A global
scale then leaves the reliability hovering in its sensitive range during contact, and its chi-square
fluctuations read as attention.

The observer knows its own camera (`msl_env.SensorConfig`: distance and bearing noise growing with
range, heading noise), so it propagates that model through the feature computation by first-order
error propagation, with the exact derivative of every variable (a distance or a bearing between
object centres, `_RELATIONS`) with respect to every camera reading it uses, vectorised over the
samples and the features (central finite differences through the feature code, which this
replaced, agree to 1.5e-6 and cost 3.5 times as much). ``ball_speed`` comes from a smoothed
finite difference of the ball position; its std follows from the position noise and the
smoothing. A global per-variable calibration factor, the median ratio of the actual second
differences to the predicted noise (`learner.observe.noise_scale.robust_noise_std` with a
reference), absorbs what the first-order model misses.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from learner.observe.features import FEATURES, Geometry
from msl_env import SensorConfig, observation_layout
from msl_env.tracking import DEFAULT_SMOOTHING

_RELATIONAL = len(FEATURES) - 1


@dataclass(frozen=True)
class CameraNoise:
    """The observer's model of its own camera: std = base + per_m x (centre distance)."""

    distance: float = 0.005
    distance_per_m: float = 0.005
    bearing: float = 0.005
    bearing_per_m: float = 0.0
    heading: float = 0.015

    @classmethod
    def from_sensor(cls, sensor: SensorConfig) -> CameraNoise:
        if not sensor.noise:
            return cls(1e-4, 0.0, 1e-4, 0.0, 1e-4)  # a noiseless camera still has a resolution
        scale = sensor.noise_scale
        return cls(
            scale * sensor.distance_noise,
            scale * sensor.distance_noise_per_m,
            scale * sensor.bearing_noise,
            scale * sensor.bearing_noise_per_m,
            scale * sensor.heading_noise,
        )


_RELATIONS: dict[str, tuple[tuple[str, str, str, float], ...]] = {
    "ball_distance": (("distance", "ball", "subject", 1.0),),
    "ball_angle": (("bearing", "ball", "subject", 1.0),),
    "receiver_distance": (("distance", "receiver", "subject", 1.0),),
    "receiver_angle": (("bearing", "receiver", "subject", 1.0),),
    "ball_receiver_angle": (
        ("bearing", "receiver", "subject", 1.0),
        ("bearing", "ball", "subject", -1.0),
    ),
    "ball_receiver_distance": (("distance", "receiver", "ball", 1.0),),
    "goal_distance": (("distance", "goal", "subject", 1.0),),
    "goal_angle": (("bearing", "goal", "subject", 1.0),),
    "ball_goal_angle": (
        ("bearing", "goal", "subject", 1.0),
        ("bearing", "ball", "subject", -1.0),
    ),
    "ball_goal_distance": (("distance", "goal", "ball", 1.0),),
    "own_goal_distance": (("distance", "own_goal", "subject", 1.0),),
    "own_goal_angle": (("bearing", "own_goal", "subject", 1.0),),
    "ball_own_goal_angle": (
        ("bearing", "own_goal", "subject", 1.0),
        ("bearing", "ball", "subject", -1.0),
    ),
    "ball_own_goal_distance": (("distance", "own_goal", "ball", 1.0),),
}
"""Each relational feature as a signed sum of terms (kind, to, from): the distance between two
object centres, or the bearing of one seen from the subject (in the subject's frame). Offsets
(surface radii) do not change a derivative. `tests/learner/observe/test_feature_noise.py` checks the
result against central finite differences through `learner.observe.features.relational_features`, so
a feature changed there without its relation here fails."""


_ROLES = ("ball", "subject", "receiver", "goal", "own_goal")
"""The objects a relation names, in the order of the columns below."""
_TERMS = max(len(terms) for terms in _RELATIONS.values())
_PLACES = max(len({r for term in terms for r in term[1:3]}) for terms in _RELATIONS.values())


def _relation_tables() -> dict[str, np.ndarray]:
    """`_RELATIONS` as arrays over the relational features (term j of feature f, padded), so
    that every feature's derivatives are one array operation per term and per object it names.
    Each feature keeps its objects in the order its terms name them (``places``): the variance
    is summed in that order, the same floating-point sums as one feature at a time."""
    names = FEATURES[:_RELATIONAL]
    shape = (_TERMS, len(names))
    tables = {
        "present": np.zeros(shape, bool),
        "distance": np.zeros(shape, bool),
        "to": np.zeros(shape, int),
        "origin": np.zeros(shape, int),
        "sign": np.zeros(shape),
        "to_place": np.zeros(shape, int),
        "origin_place": np.zeros(shape, int),
        "places": np.full((_PLACES, len(names)), -1),
        "turn": np.zeros(len(names)),
    }
    for f, name in enumerate(names):
        places = list(dict.fromkeys(r for term in _RELATIONS[name] for r in term[1:3]))
        tables["places"][: len(places), f] = [_ROLES.index(r) for r in places]
        for j, (kind, to, origin, sign) in enumerate(_RELATIONS[name]):
            tables["present"][j, f] = True
            tables["distance"][j, f] = kind == "distance"
            tables["to"][j, f], tables["origin"][j, f] = _ROLES.index(to), _ROLES.index(origin)
            tables["sign"][j, f] = sign
            tables["to_place"][j, f] = places.index(to)
            tables["origin_place"][j, f] = places.index(origin)
            tables["turn"][f] -= sign if kind == "bearing" else 0.0
    return tables


_TABLES = _relation_tables()


def feature_noise_std(
    observations: np.ndarray,
    camera: CameraNoise,
    subject: str = "passer",
    receiver: str = "receiver",
    geometry: Geometry | None = None,
    smoothing: float = DEFAULT_SMOOTHING,
) -> np.ndarray:
    """(T, len(FEATURES)) predicted noise std of every variable of `subject`, per sample; NaN
    where the variable itself is undefined (an object unseen).

    First-order propagation with exact derivatives: an object seen at centre X = (d + offset)
    e^(i b) moves by e^(i b) per metre of distance reading and by i X per radian of bearing; a
    distance |P - Q| changes by Re(conj(w) dw) / |w| and a bearing arg(w) by Im(dw / w), with
    w = P - Q; the subject's heading reading turns every bearing by -1 per radian. All features
    at once (`_TABLES`): the watcher calls this on every sample."""
    geometry = geometry or Geometry()
    obs = np.asarray(observations, dtype=float)
    if obs.ndim != 2:
        raise ValueError(f"observations must be (T, D), got shape {obs.shape}")
    layout = observation_layout("observer")
    if obs.shape[1] != layout.size:
        raise ValueError(f"expected a vector of length {layout.size}, got shape {obs.shape}")
    r, rb = geometry.robot_radius, geometry.ball_radius
    objects = ("ball", subject, receiver, "opponent_goal", "own_goal")
    offset = np.array([r + rb, 2 * r, 2 * r, r, r])
    column = [[layout.index(f"{obj}.{k}") for obj in objects] for k in ("distance", "bearing")]
    distance = obs[:, column[0]] + offset  # (T, objects)
    z = distance * np.exp(1j * obs[:, column[1]])
    visible = obs[:, [layout.index(f"{obj}.visible") for obj in objects]] > 0.5
    centre = np.where(visible, z, np.nan + 0j)
    # per object, (shift per unit reading, reading std) of its distance and its bearing reading
    moves = (
        (z / distance, camera.distance + camera.distance_per_m * distance),
        (1j * z, camera.bearing + camera.bearing_per_m * distance),
    )
    t = _TABLES
    features = np.arange(_RELATIONAL)
    gradient = np.zeros((len(obs), _RELATIONAL, _PLACES), dtype=complex)
    for j in range(_TERMS):
        w = centre[:, t["to"][j]] - centre[:, t["origin"][j]]
        with np.errstate(invalid="ignore", divide="ignore"):  # unseen: NaN, as the feature
            g = np.where(t["distance"][j], w / np.abs(w), 1j * w / np.abs(w) ** 2)
        signed = np.where(t["present"][j], t["sign"][j] * g, 0j)
        gradient[:, features, t["to_place"][j]] += signed
        gradient[:, features, t["origin_place"][j]] -= signed
    variance = np.broadcast_to((t["turn"] * camera.heading) ** 2, (len(obs), _RELATIONAL))
    for p in range(_PLACES):
        role = np.maximum(t["places"][p], 0)
        named = t["places"][p] >= 0
        for shift, std in moves:
            term = (np.real(np.conj(gradient[:, :, p]) * shift[:, role]) * std[:, role]) ** 2
            variance = variance + np.where(named, term, 0.0)
    out = np.empty((len(obs), len(FEATURES)))
    out[:, :_RELATIONAL] = np.sqrt(variance)
    out[:, -1] = _ball_speed_std(obs, camera, geometry, smoothing)
    return out


def _ball_speed_std(
    obs: np.ndarray, camera: CameraNoise, geometry: Geometry, smoothing: float
) -> np.ndarray:
    """Std of the smoothed finite-difference ball speed: position noise (radial and tangential)
    times sqrt(2) / dt for a difference, times sqrt(a / (2 - a)) for exponential smoothing."""
    layout = observation_layout("observer")
    centre = obs[:, layout.index("ball.distance")] + geometry.robot_radius + geometry.ball_radius
    radial = camera.distance + camera.distance_per_m * centre
    tangential = centre * (camera.bearing + camera.bearing_per_m * centre)
    position = np.hypot(radial, tangential)
    std = position * np.sqrt(2.0) / geometry.dt * np.sqrt(smoothing / (2.0 - smoothing))
    return np.where(obs[:, layout.index("ball.visible")] > 0.5, std, np.nan)
