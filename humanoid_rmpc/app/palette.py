"""One colour per quantity, shared by the figure, the snapshot, the video, the live view and the
Rerun recording: the measured CoP is the same red in all of them.

Colours are 8-bit sRGB. The hues are chosen to read on a white figure, on MuJoCo's dark blue
floor and on Rerun's dark background alike (no black, no white); a reference quantity is a
lighter or shifted shade of what it is the reference of (CP ξ orange, ξ_ref gold).
"""

from __future__ import annotations

RGB = tuple[int, int, int]

COLOURS: dict[str, RGB] = {
    "support": (130, 130, 130),  # 𝒫, the support polygon
    "tightened": (30, 170, 60),  # 𝒫 ⊖ 𝒩 ⊖ KZ (19)
    "cop": (225, 30, 30),  # measured (full body) / applied (LIPM) CoP
    "cop_command": (255, 140, 140),  # commanded CoP p of the tracking law (10)
    "cop_reference": (200, 0, 200),  # p_ref of the MPC
    "desired_cop": (130, 90, 230),  # p_d of the plan
    "capture_point": (255, 140, 0),  # ξ = c + ċ/ω
    "reference_cp": (230, 200, 0),  # ξ_ref
    "com": (40, 90, 230),  # the CoM (its ground projection in the scene)
    "push": (0, 185, 185),  # the push f on the CoM
    "left": (90, 150, 255),  # left sole: its contact force, CoP and footsteps
    "right": (255, 120, 200),  # right sole
    "planned": (150, 150, 150),  # footstep adaptation: the scenario's planned landings
    "ground": (60, 80, 100),  # the floor plane
    "fall": (170, 0, 0),
    "tube_gauge": (225, 30, 30),
    "limit": (170, 0, 0),  # a bound a quantity must not cross (tube boundary)
    "mpc_solve": (255, 165, 0),
    "wbc_solve": (0, 128, 255),
    "relaxed": (170, 0, 0),
    "push_x": (255, 99, 71),
    "push_y": (65, 105, 225),
    "push_norm": (0, 185, 185),
    "predicted_x": (255, 180, 160),  # the force the MPC predicted ([mpc] force_prediction)
    "predicted_y": (150, 175, 245),
}


def rgb(name: str) -> RGB:
    """8-bit colour of a quantity (Rerun)."""
    return COLOURS[name]


def rgb01(name: str) -> tuple[float, float, float]:
    """The same colour in [0, 1] (matplotlib)."""
    return tuple(c / 255.0 for c in COLOURS[name])


def rgba01(name: str, alpha: float = 1.0) -> tuple[float, float, float, float]:
    """The same colour with an opacity, in [0, 1] (MuJoCo scene geoms)."""
    return (*rgb01(name), alpha)
