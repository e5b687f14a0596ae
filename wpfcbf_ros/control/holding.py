# Copyright 2026 The wpfcbf_ros authors
#
# Licensed under the Apache License, Version 2.0 (the "License");
# you may not use this file except in compliance with the License.
# You may obtain a copy of the License at
#
#     http://www.apache.org/licenses/LICENSE-2.0
#
# Unless required by applicable law or agreed to in writing, software
# distributed under the License is distributed on an "AS IS" BASIS,
# WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express or implied.
# See the License for the specific language governing permissions and
# limitations under the License.

"""
The holding rule of coordinated entry: a robot not yet admitted circulates on the holding ring.

A held robot's virtual point tracks a nominal velocity ``v_nom`` of at most
``admission.hold_speed``, the sum of

- along the ring: ``sense clip(remaining / HOLD_RAMP, -1, 1)`` times the tangent that runs
  towards growing ring coordinate, ``remaining`` the ring distance to its gate in its sense;
- across it: ``clip(offset / HOLD_RAMP, -1, 1)`` times the ring's outward normal, ``offset`` the
  signed distance inside the ring (:meth:`~wpfcbf_ros.core.entry_geometry.EntryGeometry.
  hold_offset`), plus ``deadlock.outward`` times the normal while a neighbour is within the
  activation distance (to pass round it, as a detour does);

the part across the ring faded out near the gate (times ``|clip(remaining / HOLD_RAMP)|``),
and blended with a turn on the spot ``(0, ALIGN_GAIN wrap(phi_term - phi))`` towards the
heading target ``phi_term`` (the outward normal of Omega at r):
``u_nom = u(v_nom)`` while ``|remaining| > ALIGN_RANGE``, else
``(speed clip(offset / HOLD_RAMP, -1, 1) [|phi_term - phi| < ALIGN_HEADING], omega_align)``:
a turn on the spot and, once the robot faces its target, a drive along the heading (radial)
back onto the ring.
``remaining`` is measured from the robot's *centre*, which a turn on the spot does not move
(the virtual point does, by up to ``2 l``), so a robot that reaches its gate stays there and
turns to face as it must end; once admitted it enters along the flow line of grad Omega,
towards its slot. (Blending the turn with the motion, continuously, gave nominal turns that
cancel: robots sat still near their gates facing wrong, seen in campaigns and in a test.)

under the QP ``min |R L (u - u_nom)|^2 + w max(0, b_d - a_d u)^2`` subject to the safety, wall
and actuator rows, all **hard**. The one soft row is the ring's keep-out barrier
``h_d = Omega_d(r) - |kappa| >= 0``: ``a_d = grad Omega_d^T R(phi) L``,
``b_d = -fcbf.gamma h_d``, with ``w = HOLD_WEIGHT / |a_d S^-1|^2`` (scale-free, as the detour's),
so a held robot stays out of the ring's interior, and so out of G, unless a hard row needs it to
give way. The FCBF row is not in a held robot's QP at all: the robot is not trying to enter.
Where the hard rows are infeasible the caller goes down the ordinary ladder.
"""

from typing import Tuple

import numpy as np

from wpfcbf_ros.control.deadlock import detour_velocity, detour_weight
from wpfcbf_ros.control.exact2d import min_tracking_soft_2d_batch
from wpfcbf_ros.control.ladder import row_slack
from wpfcbf_ros.core.angles import wrap_angle
from wpfcbf_ros.core.entry_geometry import EntryGeometry
from wpfcbf_ros.params.views import ControllerAdmission

__all__ = ['ALIGN_GAIN', 'ALIGN_HEADING', 'ALIGN_RANGE', 'HOLD_RAMP', 'HOLD_WEIGHT', 'OVERSHOOT',
           'hold_commands', 'hold_velocity', 'remaining_along']

#: Distance (m) over which the nominal speed ramps down to the gate and onto the ring.
HOLD_RAMP = 0.1
#: Weight of the keep-out row's squared distance (scale-free, see the module).
HOLD_WEIGHT = 1.0
#: A robot less than this (m) past its gate in its sense turns back instead of going round.
OVERSHOOT = 0.3
#: Gain (1/s) of the turn towards phi_term near the gate.
ALIGN_GAIN = 2.0
#: Within this ring distance (m) of its gate a robot only turns, then drives radially.
ALIGN_RANGE = 0.03
#: Heading error (rad) below which a robot at its gate drives back onto the ring.
ALIGN_HEADING = 0.1


def remaining_along(geometry: EntryGeometry, r: np.ndarray, gate: np.ndarray,
                    sense: np.ndarray) -> np.ndarray:
    """Return the ring distance (m) from r (k, 2) to its gate in its sense; < 0 just past it."""
    length = geometry.ring_length
    remaining = np.mod((geometry.ring_coordinate(gate) - geometry.ring_coordinate(r)) * sense,
                       length)
    return np.where(remaining > length - OVERSHOOT, remaining - length, remaining)


def hold_velocity(geometry: EntryGeometry, r: np.ndarray, centre: np.ndarray,
                  gate: np.ndarray, sense: np.ndarray, blocked: np.ndarray, speed: float,
                  outward: float) -> np.ndarray:
    """
    Return the nominal velocities (k, 2) of held virtual points r (k, 2) (see the module).

    ``centre`` (k, 2) are the robots' centres, from which the distance to the gate is measured.
    """
    ramp = np.clip(remaining_along(geometry, centre, gate, sense) / HOLD_RAMP, -1.0, 1.0)
    along = sense * ramp * geometry.orientation
    tangent = geometry.ring_tangent(r)
    normal = np.stack((tangent[:, 1], -tangent[:, 0]), axis=-1)
    across = (np.clip(geometry.hold_offset(r) / HOLD_RAMP, -1.0, 1.0)
              + np.where(blocked, outward, 0.0)) * np.abs(ramp)
    velocity = along[:, None] * tangent + across[:, None] * normal
    size = np.hypot(velocity[:, 0], velocity[:, 1])
    return speed * velocity / np.maximum(size, 1.0)[:, None]


def hold_commands(geometry: EntryGeometry, r: np.ndarray, phi: np.ndarray, gate: np.ndarray,
                  sense: np.ndarray, blocked: np.ndarray, g: np.ndarray, h: np.ndarray,
                  admission: ControllerAdmission, outward: float, gamma: float,
                  l: float) -> Tuple[np.ndarray, np.ndarray, np.ndarray]:  # noqa: E741
    """
    Solve the holding QP of ``k`` held robots (the per-robot controller passes ``k = 1``).

    ``r`` (k, 2) virtual points, ``phi`` (k,) headings, ``gate`` (k, 2) and ``sense`` (k,) from
    the supervisor, ``blocked`` (k,) whether a neighbour is within the activation distance,
    ``g`` (k, m, 2) and ``h`` (k, m) the hard rows (safety, walls, actuators); ``admission`` the
    ``admission.*`` parameters, ``outward`` = ``deadlock.outward``, ``gamma`` = ``fcbf.gamma``
    and ``l`` = ``nid.l``. Returns the commands (k, 2), whether the hard rows were feasible (k,)
    and the keep-out row's slack (k,).
    """
    centre = r - l * np.stack((np.cos(phi), np.sin(phi)), axis=-1)
    nominal = detour_velocity(hold_velocity(geometry, r, centre, gate, sense, blocked,
                                            admission.hold_speed, outward), phi, l, 1.0)
    distance = np.abs(remaining_along(geometry, centre, gate, sense))
    error = wrap_angle(geometry.barrier.outward_heading(r[:, 0], r[:, 1]) - phi)
    radial = admission.hold_speed * np.clip(geometry.hold_offset(r) / HOLD_RAMP,
                                            -1.0, 1.0) * (np.abs(error) < ALIGN_HEADING)
    turning = distance <= ALIGN_RANGE
    nominal[turning] = np.stack((radial, ALIGN_GAIN * error), axis=-1)[turning]
    ring = geometry.ring
    grad = ring.omega_gradient(r[:, 0], r[:, 1])
    c, s = np.cos(phi), np.sin(phi)
    a = np.stack((grad[:, 0] * c + grad[:, 1] * s, l * (grad[:, 1] * c - grad[:, 0] * s)), -1)
    b = -gamma * (ring.omega(r[:, 0], r[:, 1]) - ring.abs_kappa)
    u, ok = min_tracking_soft_2d_batch(a, b, detour_weight(a, HOLD_WEIGHT, l), g, h, nominal,
                                       omega_scale=l)
    return u, ok, row_slack(a, b, u)
