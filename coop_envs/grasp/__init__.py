"""Multifinger grasp analysis, §6.2: contact models, grasp matrix, form and force closure.

Modules: :mod:`.contacts` (models and constraint bases ``B_c``), :mod:`.grasp_matrix`
((6.1)–(6.12)), :mod:`.form_closure` ((6.13)–(6.20)), :mod:`.force_closure` ((6.21) and the
Ferrari–Canny quality), :mod:`.grasp` (the :class:`Grasp` that ties them together).
"""

from coop_envs.grasp.contacts import Contact, ContactModel, InvalidContactError
from coop_envs.grasp.force_closure import (
    ferrari_canny_quality,
    is_force_closed,
    primitive_wrenches,
    support_function,
)
from coop_envs.grasp.form_closure import (
    FormClosureResult,
    first_order_form_closure,
    form_closure_analysis,
    second_order_form_closure,
)
from coop_envs.grasp.grasp import Grasp
from coop_envs.grasp.grasp_matrix import (
    contact_frame_jacobian,
    grasp_matrix,
    hand_jacobian,
    object_wrench,
    partial_grasp_matrix,
)

__all__ = [
    "Contact",
    "ContactModel",
    "FormClosureResult",
    "Grasp",
    "InvalidContactError",
    "contact_frame_jacobian",
    "ferrari_canny_quality",
    "first_order_form_closure",
    "form_closure_analysis",
    "grasp_matrix",
    "hand_jacobian",
    "is_force_closed",
    "object_wrench",
    "partial_grasp_matrix",
    "primitive_wrenches",
    "second_order_form_closure",
    "support_function",
]
