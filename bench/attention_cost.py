"""Cost of the degree of attention: online, batch and a naive per-window fit, in one run.

Synthetic observation data shaped like the paper's passing experiment: 41 episodes of 300
samples (15 s at 20 Hz) of 11 state variables, piecewise linear with random kinks, white
measurement noise, some variables angular (wrapped to (-pi, pi]) and occlusion gaps (NaN).
Measured on the same data:

- online: :class:`learner.observe.attention.OnlineAttention`, one ``update`` per sample;
- batch: :func:`learner.observe.attention.degree_of_attention`, one call per episode;
- naive: every window of every variable fitted with ``np.polyfit(t, x, 1, cov=True)``, angles
  unwrapped with ``np.unwrap`` per NaN-separated run, windows with a NaN skipped.

Prints times, the ratios naive/batch and naive/online, and whether the naive sigma^2 and A equal
ours to 1e-9. Then, on 41 recorded passes (seed 0), the whole watching pass
(`learner.observe.watcher.watch_set`: features, per-sample noise, attention, suppression, remarkable
samples) and the discovery over it (`learner.discovery.selection.discover`, empty repertoire),
timed; and the online decisions (`learner.discovery.selection.OnlineDiscovery`, one after every
episode) against re-running `discover` from scratch after every episode (total, last decision,
ratio). Run: ``python bench/attention_cost.py [--episodes 41 --length 300 --vars 11] [--no-real]``.
"""

from __future__ import annotations

import argparse
import time

import numpy as np
from timing import best_of

from learner.observe.attention import (
    AttentionConfig,
    AttentionTrace,
    OnlineAttention,
    degree_of_attention,
)
from learner.observe.noise_scale import normalisation_scale, robust_noise_std


def synthetic_episode(
    rng: np.random.Generator, length: int, n_vars: int, angular: np.ndarray
) -> np.ndarray:
    """Piecewise-linear tracks with 3-6 kinks, noise 0.01-0.1, angles wrapped, 0-3 gaps."""
    x = np.empty((length, n_vars))
    t = np.arange(length)
    for m in range(n_vars):
        kinks = np.sort(rng.choice(np.arange(20, length - 20), rng.integers(3, 7), replace=False))
        knots = np.r_[0, kinks, length - 1]
        levels = np.cumsum(rng.normal(0, 2.0, knots.size))
        x[:, m] = np.interp(t, knots, levels) + rng.normal(0, rng.uniform(0.01, 0.1), length)
        for _ in range(rng.integers(0, 4)):
            start = int(rng.integers(0, length - 20))
            x[start : start + int(rng.integers(1, 20)), m] = np.nan
    x[:, angular] = np.angle(np.exp(1j * x[:, angular]))
    return x


def naive_sigma2(x: np.ndarray, config: AttentionConfig, angular: np.ndarray) -> np.ndarray:
    """sigma^2 of eq. 4 by np.polyfit(cov=True) on every complete window of every variable."""
    u = x.copy()
    for m in np.flatnonzero(angular):
        valid = ~np.isnan(x[:, m])
        edges = np.flatnonzero(np.diff(np.r_[0, valid.astype(int), 0]))
        for start, stop in zip(edges[::2], edges[1::2], strict=True):
            u[start:stop, m] = np.unwrap(x[start:stop, m])
    n = config.window
    times = config.times
    out = np.full(x.shape, np.nan)
    for end in range(n - 1, x.shape[0]):
        for m in range(x.shape[1]):
            w = u[end - n + 1 : end + 1, m]
            if np.isnan(w).any():
                continue
            _, cov = np.polyfit(times, w, 1, cov=True)
            out[end, m] = np.hypot(cov[0, 0], cov[1, 1])
    return out


def naive_attention(sigma2: np.ndarray, scale: np.ndarray, change: str) -> np.ndarray:
    """Eqs. 3 and 5 written out per sample and variable (``change="drop"``: only decreases of R
    count, `AttentionConfig.change`)."""
    a = np.zeros(sigma2.shape[0])
    for t in range(1, sigma2.shape[0]):
        for m in range(sigma2.shape[1]):
            now, prev = sigma2[t, m], sigma2[t - 1, m]
            if np.isnan(now) or np.isnan(prev):
                continue
            r_now = 1 - now / scale[m] ** 2 if now < scale[m] ** 2 else 0.0
            r_prev = 1 - prev / scale[m] ** 2 if prev < scale[m] ** 2 else 0.0
            a[t] += max(r_prev - r_now, 0.0) if change == "drop" else abs(r_now - r_prev)
    return a


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--episodes", type=int, default=41)
    parser.add_argument("--length", type=int, default=300, help="samples per episode")
    parser.add_argument("--vars", type=int, default=11, help="state variables M")
    parser.add_argument("--window", type=int, default=AttentionConfig.window)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--repeat", type=int, default=3, help="best of R runs (online, batch)")
    parser.add_argument("--no-real", action="store_true", help="skip the recorded-passes part")
    args = parser.parse_args()
    synthetic(args)
    if not args.no_real:
        recorded(args.episodes)


def recorded(episodes: int) -> None:
    """Watching and discovery over recorded passes, as the loop runs them: batch, then online
    (a decision after every episode) against re-running the discovery from scratch after every
    episode, on the same traces."""
    from demonstrators import record
    from learner.discovery import CANDIDATES, DiscoveryConfig, OnlineDiscovery, discover
    from learner.observe.feature_noise import CameraNoise
    from learner.observe.watcher import WatchConfig, watch_set

    watch, config = WatchConfig(), DiscoveryConfig(variables=CANDIDATES)
    data = record("pass", episodes, seed=0)
    observations = [ep.observations for ep in data.episodes()]
    samples = sum(len(o) for o in observations)
    start = time.perf_counter()
    traces = watch_set(observations, watch, CameraNoise())
    t_watch = time.perf_counter() - start
    start = time.perf_counter()
    specs = discover(traces, watch, config, [], "pass").specs
    t_discover = time.perf_counter() - start
    print(
        f"recorded passes: {episodes} episodes, {samples} samples; watch_set {t_watch:.2f} s "
        f"({t_watch / samples * 1e6:.0f} us/sample), discover {t_discover:.2f} s "
        f"({len(specs)} modules)"
    )

    online = OnlineDiscovery(watch, config, [], "pass")
    t_online = []
    for trace in traces:
        start = time.perf_counter()
        online.add(trace)
        online.result()
        t_online.append(time.perf_counter() - start)
    t_scratch = []
    for n in range(1, len(traces) + 1):
        start = time.perf_counter()
        discover(traces[:n], watch, config, [], "pass")
        t_scratch.append(time.perf_counter() - start)
    print(
        f"a decision after every episode: online {sum(t_online):.2f} s in all, "
        f"{t_online[-1] * 1e3:.0f} ms for the last; from scratch {sum(t_scratch):.2f} s, "
        f"{t_scratch[-1] * 1e3:.0f} ms for the last; ratio scratch/online "
        f"{sum(t_scratch) / sum(t_online):.1f} (last {t_scratch[-1] / t_online[-1]:.1f})"
    )
    goal_search(online)


def goal_search(online) -> None:
    """The first round's goal search over every watched episode: each space located alone
    (`locate`, the definition) against all at once (`locate_spaces`, what a decision runs)."""
    from learner.discovery.arrivals import WatchedSamples
    from learner.discovery.goal_search import locate
    from learner.discovery.space_scores import _arrival_goals
    from learner.observe.features import feature_index

    data = WatchedSamples(online._episodes, online._spaces)
    labels = np.concatenate(online._remarkable) & data.counted
    start = time.perf_counter()
    rows, together = _arrival_goals(data, labels)
    t_together = time.perf_counter() - start
    start = time.perf_counter()
    alone = []
    for s in rows:
        space = data.spaces.spaces[s]
        at = data.arrivals(space, labels)
        cols = [feature_index(name) for name in space]
        alone.append(
            locate(
                space,
                data.features[at][:, cols],
                data.episode[at],
                data.n_episodes,
                data.noise[at][:, cols],
            )
        )
    t_alone = time.perf_counter() - start
    print(
        f"goal search of {len(rows)} spaces: alone {t_alone * 1e3:.0f} ms, together "
        f"{t_together * 1e3:.0f} ms, ratio alone/together {t_alone / t_together:.1f}, "
        f"same goals to the bit: {alone == together}"
    )


def synthetic(args: argparse.Namespace) -> None:

    config = AttentionConfig(window=args.window)
    rng = np.random.default_rng(args.seed)
    angular = np.arange(args.vars) % 3 == 2
    episodes = [
        synthetic_episode(rng, args.length, args.vars, angular) for _ in range(args.episodes)
    ]
    separator = np.full((1, args.vars), np.nan)  # no second difference across episodes
    joined = np.concatenate([row for ep in episodes for row in (ep, separator)])
    scale = normalisation_scale(robust_noise_std(joined, angular))
    n_samples = args.episodes * args.length
    missing = np.mean([np.isnan(ep).mean() for ep in episodes])
    print(
        f"{args.episodes} episodes x {args.length} samples x {args.vars} variables "
        f"({int(angular.sum())} angular), window {config.window}, {missing:.1%} of values missing"
    )

    def run_online() -> list[np.ndarray]:
        attention = OnlineAttention(args.vars, config, scale, angular)
        out = []
        for ep in episodes:
            attention.reset()
            out.append(np.array([attention.update(row) for row in ep]))
        return out

    def run_batch() -> list[AttentionTrace]:
        return [degree_of_attention(ep, config, scale, angular) for ep in episodes]

    t_online, online_a = best_of(args.repeat, run_online)
    t_batch, batch = best_of(args.repeat, run_batch)
    start = time.perf_counter()
    naive_s2 = [naive_sigma2(ep, config, angular) for ep in episodes]
    t_fit = time.perf_counter() - start
    naive_a = [naive_attention(s2, scale, config.change) for s2 in naive_s2]
    t_naive = time.perf_counter() - start

    per_sample = t_online / n_samples * 1e6
    print(
        f"online : {t_online:8.3f} s  {per_sample:7.2f} us/sample  "
        f"{per_sample / args.vars:6.2f} us/sample/variable"
    )
    print(f"batch  : {t_batch:8.3f} s  {t_batch / n_samples * 1e6:7.2f} us/sample")
    print(
        f"naive  : {t_naive:8.3f} s  {t_naive / n_samples * 1e6:7.2f} us/sample  "
        f"({t_fit:.3f} s of it in np.polyfit)"
    )
    print(f"ratio naive/batch  = {t_naive / t_batch:8.1f}")
    print(f"ratio naive/online = {t_naive / t_online:8.1f}")

    s2_ours = np.concatenate([tr.sigma2_raw for tr in batch])
    s2_naive = np.concatenate(naive_s2)
    same_nan = bool(np.array_equal(np.isnan(s2_ours), np.isnan(s2_naive)))
    rel = np.nanmax(np.abs(s2_ours - s2_naive) / s2_naive)
    a_ours, a_online, a_naive = (
        np.concatenate(v) for v in ([tr.A for tr in batch], online_a, naive_a)
    )
    d_batch = np.abs(a_ours - a_naive).max()
    d_online = np.abs(a_online - a_naive).max()
    ok = same_nan and rel < 1e-9 and d_batch < 1e-9 and d_online < 1e-9
    print(f"sigma^2 batch vs naive: same NaN pattern {same_nan}, max relative diff {rel:.1e}")
    print(f"A max abs diff: batch vs naive {d_batch:.1e}, online vs naive {d_online:.1e}")
    print(f"naive equals ours to 1e-9: {ok}")


if __name__ == "__main__":
    main()
