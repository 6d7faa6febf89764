"""The paper's Table I as data, and how a discovered module is compared with it.

Paper (Nishi, Takahashi, Asada), Table I: LM1 {distance to ball 0.05, angle to ball 0.00};
LM2 {angle between ball and receiver 0.00, angle to ball 0.00, distance to ball arbitrary};
LM3 {angle between ball and goal 0.00, angle to ball 0.00, distance to ball arbitrary}.

A discovered module *matches* a paper module when it reaches the paper's defining variable at
the paper's value, has every other paper variable with a value near that value (reached or
held: ``keep``), has a paper-arbitrary variable as ``any``, ``keep`` or not at all, and reaches
no variable the paper does not list. One equivalence is allowed and
reported: with the ball straight ahead (angle to ball 0, which both LM2 and LM3 require), the
angle between ball and receiver *is* the angle to the receiver (likewise for the goal), so
``receiver_angle`` stands for ``ball_receiver_angle`` and ``goal_angle`` for ``ball_goal_angle``.
"""

from __future__ import annotations

from learner.discovery.spec import ModuleSpec

ARBITRARY = "arbitrary"
PAPER_TABLE_I: dict[str, dict[str, float | str]] = {
    "LM1": {"ball_distance": 0.05, "ball_angle": 0.0},
    "LM2": {"ball_receiver_angle": 0.0, "ball_angle": 0.0, "ball_distance": ARBITRARY},
    "LM3": {"ball_goal_angle": 0.0, "ball_angle": 0.0, "ball_distance": ARBITRARY},
}
"""Variables and goal centres of the paper's modules (our feature names)."""
DEFINING = {"LM1": "ball_distance", "LM2": "ball_receiver_angle", "LM3": "ball_goal_angle"}
"""The variable each paper module is about: what it reaches."""
EQUIVALENT = {"receiver_angle": "ball_receiver_angle", "goal_angle": "ball_goal_angle"}
"""Our variable -> the paper's, interchangeable when the ball is straight ahead."""
TOLERANCE = {"distance": 0.1, "angle": 0.15}
"""How close a goal centre must be to the paper's (m, rad)."""


def _paper_name(name: str) -> str:
    return EQUIVALENT.get(name, name)


def _close(name: str, ours: float, paper: float) -> bool:
    kind = "angle" if "angle" in name else "distance"
    return abs(ours - paper) <= TOLERANCE[kind]


def matches(spec: ModuleSpec, paper_module: str) -> bool:
    """Whether `spec` is the paper's `paper_module` (see the module docstring)."""
    paper = PAPER_TABLE_I[paper_module]
    ours: dict = {}
    for v in spec.variables:  # a reached variable stands for its equivalent over a kept one
        name = _paper_name(v.name)
        if name not in ours or (v.role == "reach" and ours[name].role != "reach"):
            ours[name] = v
    defining = ours.get(DEFINING[paper_module])
    if (
        defining is None
        or defining.role != "reach"
        or not _close(defining.name, defining.centre, paper[DEFINING[paper_module]])
    ):
        return False
    if any(v.role == "reach" and name not in paper for name, v in ours.items()):
        return False
    for name, value in paper.items():
        v = ours.get(name)
        if value == ARBITRARY:
            continue  # absent, any, or held (a stricter goal than the paper's) are all fine
        if v is None or v.role == "any" or not _close(name, v.centre, value):
            return False
    return True


def best_match(specs: list[ModuleSpec], paper_module: str) -> ModuleSpec | None:
    found = [s for s in specs if matches(s, paper_module)]
    return found[0] if found else None


def describe(spec: ModuleSpec) -> list[tuple[str, str]]:
    """(variable, goal) rows for a table: the centre, ``arbitrary`` for ``any``, and the role."""
    rows = []
    for v in spec.variables:
        goal = ARBITRARY if v.arbitrary else f"{v.centre:.2f} ± {v.tolerance:.2f}"
        rows.append((v.name, f"{goal} ({v.role})"))
    return rows


PAPER_BEHAVIOURS: dict[str, tuple[str, ...]] = {"pass": ("LM1", "LM2"), "shoot": ("LM1", "LM3")}
"""The paper's modules each of its behaviours is made of (shots reuse the passes' LM1)."""


def recovered(behavior: str, new: list[ModuleSpec], reused: list[ModuleSpec]) -> bool | None:
    """Whether watching `behavior` left the repertoire with its paper modules, each matched by
    exactly one module among the `reused` and the `new` ones (a second approach found while
    watching shots is a miss); None for a behaviour outside the paper."""
    if behavior not in PAPER_BEHAVIOURS:
        return None
    known = [*reused, *new]
    return all(sum(matches(s, m) for s in known) == 1 for m in PAPER_BEHAVIOURS[behavior])
