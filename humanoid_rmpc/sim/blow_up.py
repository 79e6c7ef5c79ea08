"""MuJoCo blow-up detection: the warnings that mean the simulation is no longer the model's.

MuJoCo flags a diverging simulation with warnings (NaN, Inf or huge qacc, qpos or qvel; a full
contact or constraint buffer; bad controls) and resets the state itself after the first three.
:class:`BlowUpWatch` compares their counters with the last ones seen; the plant checks it after
every MuJoCo step, so a run stops at the step the simulation failed instead of reading the reset
state (which looked like a fall at t ≈ 0). MuJoCo's own warning text goes to this module's
logger at debug level, not to ``MUJOCO_LOG.TXT``.
"""

from __future__ import annotations

import logging

import mujoco

log = logging.getLogger(__name__)

# MuJoCo warnings that mean the simulation is no longer the model's (INERTIA is a model check).
BLOW_UP_WARNINGS = {
    mujoco.mjtWarning.mjWARN_BADQACC: "NaN, Inf or huge acceleration (bad qacc)",
    mujoco.mjtWarning.mjWARN_BADQVEL: "NaN, Inf or huge velocity (bad qvel)",
    mujoco.mjtWarning.mjWARN_BADQPOS: "NaN, Inf or huge position (bad qpos)",
    mujoco.mjtWarning.mjWARN_BADCTRL: "NaN, Inf or huge control (bad ctrl)",
    mujoco.mjtWarning.mjWARN_CONTACTFULL: "contact buffer full",
    mujoco.mjtWarning.mjWARN_CNSTRFULL: "constraint buffer full",
}
RESETTING = {
    mujoco.mjtWarning.mjWARN_BADQACC,
    mujoco.mjtWarning.mjWARN_BADQVEL,
    mujoco.mjtWarning.mjWARN_BADQPOS,
}


def _mujoco_warning(text: str) -> None:
    log.debug("MuJoCo: %s", text)


class BlowUpWatch:
    """The blow-up warnings of one ``mujoco.MjData``; ``failure`` is what MuJoCo reported (a
    one-line reason), once the simulation blew up, else None."""

    def __init__(self, data: mujoco.MjData) -> None:
        mujoco.set_mju_user_warning(_mujoco_warning)
        self._kinds = [int(w) for w in BLOW_UP_WARNINGS]
        self._stats = data.warning
        self._numbers = data.warning.number  # a live view of every warning's counter
        self.failure: str | None = None
        self.reset()

    def reset(self) -> None:
        """Forget past warnings (after ``mj_resetData`` or a new initial state)."""
        self.failure = None
        self._seen = self._numbers.tolist()

    def check(self, t: float) -> bool:
        """Whether the MuJoCo step that ended at time t [s] raised a blow-up warning (which sets
        :attr:`failure`)."""
        numbers = self._numbers.tolist()  # one call a step: the counters, then compare lists
        if numbers == self._seen:
            return False
        seen, self._seen = self._seen, numbers
        for kind in self._kinds:
            if numbers[kind] != seen[kind]:
                warning = mujoco.mjtWarning(kind)
                what = f"{BLOW_UP_WARNINGS[warning]} at dof {self._stats[kind].lastinfo}"
                if warning in RESETTING:
                    what += "; MuJoCo reset the state"
                self.failure = f"simulation blew up at t = {t:.3f} s (MuJoCo: {what})"
                return True
        return False  # a warning that is not a blow-up (e.g. a model check)
