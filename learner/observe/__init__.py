"""What the observer computes from each watched sample (paper III-C, III-D).

=================  ============================================================================
`features`         demonstrator-centric variables from the observer's camera; its own variables
`feature_noise`    each variable's noise, propagated from the observer's camera model
`noise_scale`      robust noise estimates, the attention model's normalisation
`attention`        local linear models, reliability, degree of attention (eqs. 1-5)
`suppression`      module reliability and suppressed attention (eqs. 6-9)
`motion`           the demonstrator acting, and recognised kicks
`watcher`          all of the above per sample (`Watcher`) or per recorded set (`watch_set`)
`explained`        the attention that known modules explain, before and after suppression
=================  ============================================================================
"""

from learner.observe.attention import AttentionConfig, OnlineAttention, degree_of_attention
from learner.observe.explained import attention_share, explained_segments
from learner.observe.feature_noise import CameraNoise, feature_noise_std
from learner.observe.features import (
    ANGULAR,
    FEATURES,
    demonstrator_features,
    feature_index,
    own_features,
)
from learner.observe.motion import MotionConfig
from learner.observe.suppression import OnlineSuppression, SuppressionConfig, suppress
from learner.observe.watcher import EpisodeTrace, WatchConfig, Watcher, watch_set

__all__ = [
    "ANGULAR",
    "FEATURES",
    "AttentionConfig",
    "CameraNoise",
    "EpisodeTrace",
    "MotionConfig",
    "OnlineAttention",
    "OnlineSuppression",
    "SuppressionConfig",
    "WatchConfig",
    "Watcher",
    "attention_share",
    "degree_of_attention",
    "demonstrator_features",
    "explained_segments",
    "feature_index",
    "feature_noise_std",
    "own_features",
    "suppress",
    "watch_set",
]
