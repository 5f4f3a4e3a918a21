"""Multi-arm statics and hybrid position/force control of a grasped object, §6.3.2–§6.3.6.

* :mod:`~coop_envs.cooperation.load_sharing`: E_{6×6p} (6.40), load-sharing inverse (6.48),
  null-space projector (6.41);
* :mod:`~coop_envs.cooperation.internal_basis`: internal-wrench bases Q, U, V (6.42)–(6.67);
* :mod:`~coop_envs.cooperation.team`: the natural basis of a team of robots (6.71)–(6.80);
* :mod:`~coop_envs.cooperation.virtual_linkage`: the virtual linkage (6.50)–(6.61);
* :mod:`~coop_envs.cooperation.hybrid`: the hybrid position/force law (6.81)–(6.88).
"""

from coop_envs.cooperation.hybrid import (
    HybridPositionForceLaw,
    SelectionError,
    damped_pseudo_inverse,
    force_displacement,
    hybrid_displacement,
    joint_update,
    object_pose_error,
    relative_pose_errors,
    relative_poses,
    selection_vector,
    virtual_stick_references,
)
from coop_envs.cooperation.internal_basis import (
    DependentDefinitionsError,
    InternalWrenchBasis,
    InternalWrenchDefinitionError,
    definition_coefficients,
    pair_label,
)
from coop_envs.cooperation.load_sharing import (
    LoadSharingError,
    check_weights,
    distribute_wrench,
    load_sharing_inverse,
    null_space_projector,
    sum_matrix,
)
from coop_envs.cooperation.team import team_basis, team_definitions
from coop_envs.cooperation.virtual_linkage import (
    RankDeficientLinkageError,
    VirtualLinkage,
    force_transmission_matrices,
    grasp_description_matrix,
    linkage_pairs,
    solve_virtual_linkage,
    virtual_linkage,
    virtual_linkage_matrix,
)

__all__ = [
    "DependentDefinitionsError",
    "HybridPositionForceLaw",
    "InternalWrenchBasis",
    "InternalWrenchDefinitionError",
    "LoadSharingError",
    "RankDeficientLinkageError",
    "SelectionError",
    "VirtualLinkage",
    "check_weights",
    "damped_pseudo_inverse",
    "definition_coefficients",
    "distribute_wrench",
    "force_displacement",
    "force_transmission_matrices",
    "grasp_description_matrix",
    "hybrid_displacement",
    "joint_update",
    "linkage_pairs",
    "load_sharing_inverse",
    "null_space_projector",
    "object_pose_error",
    "pair_label",
    "relative_pose_errors",
    "relative_poses",
    "selection_vector",
    "solve_virtual_linkage",
    "sum_matrix",
    "team_basis",
    "team_definitions",
    "virtual_linkage",
    "virtual_linkage_matrix",
    "virtual_stick_references",
]
