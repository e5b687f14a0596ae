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
The weighted polar Lp finite-time barrier of the paper (eq. 7, 8, 10, 16; Definition 2).

Every method takes numpy arrays (or scalars) and broadcasts them over leading dimensions, so
the whole fleet is evaluated in one call. Positions are those of the *virtual point*
``r = (x, y) + l (cos phi, sin phi)`` of the near-identity diffeomorphism.
"""

from dataclasses import dataclass
import math
from typing import NamedTuple, Optional, Tuple

import numpy as np
from numpy.typing import ArrayLike

from wpfcbf_ros.core.angles import wrap_angle
from wpfcbf_ros.core.arrays import stacked_pair
from wpfcbf_ros.errors import BarrierDomainError, ParameterError

__all__ = ['BarrierState', 'PointState', 'PolarTerms', 'WeightedPolarBarrier', 'virtual_point']

#: Below this polar radius R_G the barrier is reported undefined (the polar centre).
POLAR_CENTRE_TOLERANCE = 1e-9


def virtual_point(x: ArrayLike, y: ArrayLike, phi: ArrayLike,
                  l: float) -> Tuple[np.ndarray, np.ndarray]:  # noqa: E741
    """Virtual point ``r = (x, y) + l (cos phi, sin phi)`` of the near-identity diffeomorphism."""
    phi = np.asarray(phi, dtype=float)
    return (np.asarray(x, dtype=float) + l * np.cos(phi),
            np.asarray(y, dtype=float) + l * np.sin(phi))


class BarrierState(NamedTuple):
    """
    Everything the controller needs from one barrier evaluation (all broadcast shapes).

    Attributes
    ----------
    value : numpy.ndarray
        Upsilon, shape ``(...)``.
    gradient : numpy.ndarray
        dUpsilon/d(r_x, r_y, phi), shape ``(..., 3)``.
    lie : numpy.ndarray
        L_g Upsilon acting on ``(v, omega)``, shape ``(..., 2)``.

    """

    value: np.ndarray
    gradient: np.ndarray
    lie: np.ndarray


class PolarTerms(NamedTuple):
    """
    The polar terms at virtual points r (all broadcast shapes), from which the rest derives.

    ``a = (R_G - 1) / sigma2`` and ``b = wrap(theta_G - theta_0) / sigma1``, shape ``(...)``,
    and their gradients with respect to r, shape ``(..., 2)``.
    """

    a: np.ndarray
    b: np.ndarray
    grad_a: np.ndarray
    grad_b: np.ndarray


class PointState(NamedTuple):
    """
    One robot's barrier evaluation (plain floats), from :meth:`WeightedPolarBarrier.point`.

    ``defined`` is False at the polar centre or on non-finite input; the other fields are
    then 0.
    """

    defined: bool
    value: float
    lie_v: float
    lie_omega: float
    phi_term: float


_UNDEFINED = PointState(False, 0.0, 0.0, 0.0, 0.0)


@dataclass(frozen=True)
class WeightedPolarBarrier:
    r"""
    Weighted polar Lp barrier Upsilon on the full unicycle state (paper eq. 16).

    .. math::

        \Upsilon(r, \phi) = |\kappa| - \left(\mu_1 a^p + \mu_1 b^p + \mu_2 c^p\right)^{1/p},
        \quad a = \frac{R_\Gamma - 1}{\sigma_2},\;
        b = \frac{\mathrm{wrap}(\theta_\Gamma - \theta_0)}{\sigma_1},\;
        c = \frac{|\kappa|\,\mathrm{wrap}(\phi - \phi_{term})}{\sigma_3}

    with ``R_G = |Gamma(r)|``, ``Gamma(r) = (kappa r_x, kappa r_y + 1)`` (eq. 7) and
    ``theta_G = atan2(sign(kappa) (kappa r_y + 1), |kappa| r_x)`` (eq. 8, continuous form),
    ``theta_0 = sign(kappa) pi / 2``. Eq. 10 is the special case ``mu1 = 1, mu2 = mu``.

    Parameters
    ----------
    kappa : float
        Curvature of the bent rectangle, non-zero; the polar centre is ``(0, -1/kappa)``.
    sigma1, sigma2, sigma3 : float
        Angular, radial and heading scales, positive.
    p : int
        Even exponent, at least 2.
    mu1, mu2 : float
        Weights of the position terms (``mu1 >= 0``) and of the heading term (``mu2 > 0``).

    """

    kappa: float
    sigma1: float
    sigma2: float
    sigma3: float
    p: int = 4
    mu1: float = 1.0
    mu2: float = 100.0

    def __post_init__(self) -> None:
        """Check every argument; raise ParameterError naming the first bad one."""
        for name in ('kappa', 'sigma1', 'sigma2', 'sigma3', 'mu1', 'mu2'):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, (int, float)) \
                    or not math.isfinite(value):
                raise ParameterError(name, f'expected a finite number, got {value!r}')
        if self.kappa == 0.0:
            raise ParameterError('kappa', 'expected a non-zero value, got 0')
        for name in ('sigma1', 'sigma2', 'sigma3'):
            if getattr(self, name) <= 0.0:
                raise ParameterError(name, f'expected > 0, got {getattr(self, name)!r}')
        if isinstance(self.p, bool) or not isinstance(self.p, (int, np.integer)) \
                or self.p < 2 or self.p % 2:
            raise ParameterError('p', f'expected an even integer >= 2, got {self.p!r}')
        if self.mu1 < 0.0:
            raise ParameterError('mu1', f'expected >= 0, got {self.mu1!r}')
        if self.mu2 <= 0.0:
            raise ParameterError('mu2', f'expected > 0, got {self.mu2!r}')

    # -- geometry -------------------------------------------------------------------------
    @property
    def abs_kappa(self) -> float:
        """Return |kappa|, the level of the boundary of G in Omega."""
        return abs(self.kappa)

    @property
    def theta0(self) -> float:
        """Return theta_0 = sign(kappa) pi / 2 (Definition 2)."""
        return math.copysign(math.pi / 2.0, self.kappa)

    @property
    def polar_centre(self) -> Tuple[float, float]:
        """Return the point (0, -1/kappa) where R_G = 0 and the barrier is undefined."""
        return (0.0, -1.0 / self.kappa)

    def with_weights(self, mu1: float, mu2: float) -> 'WeightedPolarBarrier':
        """Return the same barrier with other weights (Algorithm 1 switches them)."""
        return WeightedPolarBarrier(self.kappa, self.sigma1, self.sigma2, self.sigma3, self.p,
                                    float(mu1), float(mu2))

    def is_defined(self, rx: ArrayLike, ry: ArrayLike) -> np.ndarray:
        """Boolean mask: finite input and away from the polar centre."""
        rx, ry = np.asarray(rx, dtype=float), np.asarray(ry, dtype=float)
        if rx.shape != ry.shape:
            rx, ry = np.broadcast_arrays(rx, ry)
        k = self.kappa
        with np.errstate(invalid='ignore', over='ignore'):
            radius = np.hypot(k * rx, k * ry + 1.0)
        return np.isfinite(radius) & (radius > POLAR_CENTRE_TOLERANCE)

    def polar_terms(self, rx: ArrayLike, ry: ArrayLike) -> PolarTerms:
        """
        Return the polar terms a, b at r and their gradients; raise where undefined.

        Every other quantity at r derives from them: a caller that needs several (the fleet
        controller: the outward heading, Upsilon, grad Omega) evaluates them once and passes
        them to the ``*_of`` methods.
        """
        rx, ry = np.asarray(rx, dtype=float), np.asarray(ry, dtype=float)
        if rx.shape != ry.shape:
            rx, ry = np.broadcast_arrays(rx, ry)
        k = self.kappa
        gx = k * rx
        gy = k * ry + 1.0
        radius = np.hypot(gx, gy)
        defined = np.isfinite(radius) & (radius > POLAR_CENTRE_TOLERANCE)
        if not defined.all():
            idx = np.argwhere(~defined)[0] if rx.ndim else ()
            raise BarrierDomainError(
                f'barrier undefined at r = ({rx[tuple(idx)]!r}, {ry[tuple(idx)]!r}): expected '
                f'finite values away from the polar centre {self.polar_centre}')
        sgn = 1.0 if k > 0 else -1.0
        theta = np.arctan2(sgn * gy, abs(k) * rx)
        a = (radius - 1.0) / self.sigma2
        b = wrap_angle(theta - self.theta0) / self.sigma1
        # grad R_G = kappa Gamma / R_G ; grad theta_G = kappa (-Gamma_y, Gamma_x) / R_G^2
        grad_a = stacked_pair(k * gx, k * gy)
        grad_a /= (self.sigma2 * radius)[..., None]
        grad_b = stacked_pair(-k * gy, k * gx)
        grad_b /= (self.sigma1 * radius**2)[..., None]
        return PolarTerms(a, b, grad_a, grad_b)

    def polar_coordinates(self, rx: ArrayLike, ry: ArrayLike) -> Tuple[np.ndarray, np.ndarray]:
        """Return ``(a, b)``, the normalised radial and angular terms at r."""
        a, b, _, _ = self.polar_terms(rx, ry)
        return a, b

    def _heading_term(self, phi: ArrayLike, phi_term: ArrayLike) -> np.ndarray:
        phi = np.asarray(phi, dtype=float)
        phi_term = np.asarray(phi_term, dtype=float)
        if not (np.isfinite(phi).all() and np.isfinite(phi_term).all()):
            raise BarrierDomainError('barrier undefined: phi and phi_term must be finite')
        return self.abs_kappa * wrap_angle(phi - phi_term) / self.sigma3

    # -- Omega (Definition 2) -------------------------------------------------------------
    def omega(self, rx: ArrayLike, ry: ArrayLike) -> np.ndarray:
        """Omega(r) = (a^p + b^p)^(1/p), the weighted polar Lp function (Definition 2)."""
        a, b, _, _ = self.polar_terms(rx, ry)
        return (a**self.p + b**self.p) ** (1.0 / self.p)

    def omega_gradient(self, rx: ArrayLike, ry: ArrayLike) -> np.ndarray:
        """Return grad Omega(r), shape (..., 2); zero where Omega = 0."""
        return self.omega_gradient_of(self.polar_terms(rx, ry))

    def omega_gradient_of(self, terms: PolarTerms) -> np.ndarray:
        """Return :meth:`omega_gradient` from the polar terms :meth:`polar_terms` returns."""
        a, b, grad_a, grad_b = terms
        p = self.p
        norm = (a**p + b**p) ** (1.0 / p)
        safe = np.where(norm > 0.0, norm, 1.0)
        wa = np.where(norm > 0.0, (a / safe) ** (p - 1), 0.0)
        wb = np.where(norm > 0.0, (b / safe) ** (p - 1), 0.0)
        return wa[..., None] * grad_a + wb[..., None] * grad_b

    def outward_heading(self, rx: ArrayLike, ry: ArrayLike) -> np.ndarray:
        """
        Heading of grad Omega at r: the outward normal of the level set (mode ``gradient``).

        Where grad Omega vanishes (Omega = 0, the set's centre) the radial direction of the
        polar map, grad R_G, is used instead.
        """
        terms = self.polar_terms(rx, ry)
        return self.outward_heading_of(terms, self.omega_gradient_of(terms))

    def outward_heading_of(self, terms: PolarTerms, gradient: np.ndarray) -> np.ndarray:
        """Return :meth:`outward_heading` from the polar terms and grad Omega at r."""
        degenerate = np.hypot(gradient[..., 0], gradient[..., 1]) <= 1e-12
        g = np.where(degenerate[..., None], terms.grad_a, gradient)
        return np.arctan2(g[..., 1], g[..., 0])

    # -- Upsilon (eq. 16) -----------------------------------------------------------------
    def value(self, rx: ArrayLike, ry: ArrayLike, phi: ArrayLike,
              phi_term: ArrayLike) -> np.ndarray:
        """Upsilon(r, phi) (eq. 16); G = {Upsilon >= 0}."""
        a, b, _, _ = self.polar_terms(rx, ry)
        c = self._heading_term(phi, phi_term)
        p = self.p
        s = self.mu1 * (a**p + b**p) + self.mu2 * c**p
        return self.abs_kappa - s ** (1.0 / p)

    def evaluate(self, rx: ArrayLike, ry: ArrayLike, phi: ArrayLike, phi_term: ArrayLike,
                 l: float, mu1: Optional[ArrayLike] = None,  # noqa: E741
                 mu2: Optional[ArrayLike] = None) -> BarrierState:
        """
        Upsilon, its gradient and its Lie derivative in one pass (the controller's call).

        With ``n = S^(1/p)``, ``S = mu1 a^p + mu1 b^p + mu2 c^p``:
        ``dU/dz = -(1/p) S^(1/p - 1) dS/dz = -(mu1 (a/n)^(p-1) da/dz + mu1 (b/n)^(p-1) db/dz
        + mu2 (c/n)^(p-1) dc/dz)``, a form that stays finite as S -> 0; the gradient is 0 where
        S = 0. ``L_g Upsilon = [dU/dr . R(phi) e1, l dU/dr . R(phi) e2 + dU/dphi]`` (eq. 9, 12).
        ``mu1`` and ``mu2`` (arrays broadcasting with the state) override the barrier's weights,
        so robots in different stages of Algorithm 1 are evaluated in one call.
        """
        return self.evaluate_of(self.polar_terms(rx, ry), phi, phi_term, l, mu1, mu2)

    def evaluate_of(self, terms: PolarTerms, phi: ArrayLike, phi_term: ArrayLike,
                    l: float, mu1: Optional[ArrayLike] = None,  # noqa: E741
                    mu2: Optional[ArrayLike] = None) -> BarrierState:
        """Return :meth:`evaluate` from the polar terms at r (:meth:`polar_terms`)."""
        a, b, grad_a, grad_b = terms
        c = self._heading_term(phi, phi_term)
        if not (a.ndim and a.shape == b.shape == c.shape):
            a, b, c = np.broadcast_arrays(a, b, c)
        p = self.p
        mu1 = self.mu1 if mu1 is None else np.asarray(mu1, dtype=float)
        mu2 = self.mu2 if mu2 is None else np.asarray(mu2, dtype=float)
        s = mu1 * (a**p + b**p) + mu2 * c**p
        norm = s ** (1.0 / p)
        positive = norm > 0.0
        safe = np.where(positive, norm, 1.0)
        wa = np.where(positive, mu1 * (a / safe) ** (p - 1), 0.0)
        wb = np.where(positive, mu1 * (b / safe) ** (p - 1), 0.0)
        wc = np.where(positive, mu2 * (c / safe) ** (p - 1), 0.0)
        grad_r = -(wa[..., None] * grad_a + wb[..., None] * grad_b)
        grad_phi = -wc * (self.abs_kappa / self.sigma3)
        gradient = np.concatenate((grad_r, grad_phi[..., None]), axis=-1)
        phi = np.asarray(phi, dtype=float)
        if phi.shape != grad_phi.shape:
            phi = np.broadcast_to(phi, grad_phi.shape)
        cos, sin = np.cos(phi), np.sin(phi)
        lie_v = grad_r[..., 0] * cos + grad_r[..., 1] * sin
        lie_w = l * (-grad_r[..., 0] * sin + grad_r[..., 1] * cos) + grad_phi
        return BarrierState(self.abs_kappa - norm, gradient, stacked_pair(lie_v, lie_w))

    def point(self, rx: float, ry: float, phi: float, l: float,  # noqa: E741
              phi_term: Optional[float] = None) -> PointState:
        """
        Evaluate Upsilon and L_g Upsilon at one state, in one pass on plain floats.

        The controller's hot path: the same formulas as :meth:`evaluate` (and, when
        ``phi_term`` is None, the target heading of :meth:`outward_heading`), without numpy's
        per-call overhead on scalars. Never raises: an undefined point gives ``defined=False``.
        """
        k = self.kappa
        gx, gy = k * rx, k * ry + 1.0
        radius = math.hypot(gx, gy)
        if not (math.isfinite(radius) and math.isfinite(phi) and radius > POLAR_CENTRE_TOLERANCE):
            return _UNDEFINED
        p = self.p
        a = (radius - 1.0) / self.sigma2
        theta = math.atan2(gy if k > 0 else -gy, abs(k) * rx)
        rel = theta - self.theta0
        rel = math.pi - (math.pi - rel) % (2.0 * math.pi)
        b = rel / self.sigma1
        # grad a = kappa Gamma / (sigma2 R) ; grad b = kappa (-Gamma_y, Gamma_x) / (sigma1 R^2)
        sa = k / (self.sigma2 * radius)
        sb = k / (self.sigma1 * radius * radius)
        if phi_term is None:
            omega = (a**p + b**p) ** (1.0 / p)
            if omega > 0.0:
                wa, wb = (a / omega) ** (p - 1), (b / omega) ** (p - 1)
                ox, oy = wa * sa * gx - wb * sb * gy, wa * sa * gy + wb * sb * gx
            else:
                ox, oy = 0.0, 0.0
            if math.hypot(ox, oy) <= 1e-12:
                ox, oy = sa * gx, sa * gy
            phi_term = math.atan2(oy, ox)
        elif not math.isfinite(phi_term):
            return _UNDEFINED
        err = phi - phi_term
        err = math.pi - (math.pi - err) % (2.0 * math.pi)
        c = self.abs_kappa * err / self.sigma3
        norm = (self.mu1 * (a**p + b**p) + self.mu2 * c**p) ** (1.0 / p)
        if norm > 0.0:
            wa = self.mu1 * (a / norm) ** (p - 1)
            wb = self.mu1 * (b / norm) ** (p - 1)
            grad_x = -(wa * sa * gx - wb * sb * gy)
            grad_y = -(wa * sa * gy + wb * sb * gx)
            grad_phi = -self.mu2 * (c / norm) ** (p - 1) * (self.abs_kappa / self.sigma3)
        else:
            grad_x = grad_y = grad_phi = 0.0
        cos, sin = math.cos(phi), math.sin(phi)
        return PointState(True, self.abs_kappa - norm, grad_x * cos + grad_y * sin,
                          l * (grad_y * cos - grad_x * sin) + grad_phi, phi_term)

    def gradient(self, rx: ArrayLike, ry: ArrayLike, phi: ArrayLike,
                 phi_term: ArrayLike) -> np.ndarray:
        """Return dUpsilon/d(r_x, r_y, phi), shape (..., 3); phi_term held fixed."""
        return self.evaluate(rx, ry, phi, phi_term, 0.0).gradient

    def lie_derivative(self, rx: ArrayLike, ry: ArrayLike, phi: ArrayLike, phi_term: ArrayLike,
                       l: float) -> np.ndarray:  # noqa: E741
        """L_g Upsilon, shape (..., 2): the row acting on (v, omega) under dynamics (9)."""
        return self.evaluate(rx, ry, phi, phi_term, l).lie
