"""Walking machinery as pure math (layer 2 of docs/design.md): ZMP preview control (Kajita 2003),
footsteps and their ZMP reference, swing-foot trajectories, the support polygon and ZMP margin,
the on-line footstep planner of §6.4.1, the leader–follower step law (6.90), and the walking
pattern generator that ties them together each control period."""

from coop_envs.walking.footsteps import (
    Foot,
    Footstep,
    Segment,
    StepLimits,
    SupportPhase,
    ZmpReference,
    footsteps_from_velocity,
    plan_segments,
    planar_rotation,
    samples_in,
    wrap_angle,
    zmp_reference,
)
from coop_envs.walking.gait import GaitConfig, GaitSample, WalkingPatternGenerator
from coop_envs.walking.planner import (
    FootErrors,
    FootstepPlanner,
    PlannerConfig,
    reference_pose_from_hands,
)
from coop_envs.walking.preview import (
    PreviewConfig,
    PreviewGains,
    PreviewState,
    ZmpPreviewController,
    preview_gains,
)
from coop_envs.walking.step_pd import StepCommand, StepPDConfig, step_pd
from coop_envs.walking.support import (
    SoleGeometry,
    convex_hull,
    signed_distance,
    sole_corners,
    support_polygon,
)
from coop_envs.walking.swing import SwingConfig, SwingSample, swing_trajectory

__all__ = [
    "Foot",
    "FootErrors",
    "Footstep",
    "FootstepPlanner",
    "GaitConfig",
    "GaitSample",
    "PlannerConfig",
    "PreviewConfig",
    "PreviewGains",
    "PreviewState",
    "Segment",
    "SoleGeometry",
    "StepCommand",
    "StepLimits",
    "StepPDConfig",
    "SupportPhase",
    "SwingConfig",
    "SwingSample",
    "WalkingPatternGenerator",
    "ZmpPreviewController",
    "ZmpReference",
    "convex_hull",
    "footsteps_from_velocity",
    "plan_segments",
    "planar_rotation",
    "preview_gains",
    "reference_pose_from_hands",
    "samples_in",
    "signed_distance",
    "sole_corners",
    "step_pd",
    "support_polygon",
    "swing_trajectory",
    "wrap_angle",
    "zmp_reference",
]
